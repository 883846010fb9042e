"""Does every text of the a2b panels fit the sidebar? Runs inside Blender
(ui_driver.py, in a real window at the sidebar's default width): each panel's
draw() is called with a recording stand-in for its layout, which lays the
items out as Blender's layout engine does for these panels, and every text is
measured with blf in the UI's font and size:

- a panel's items are W − 2.55 units wide (the category tabs, the panel's
  margins and the scroll bar); a box takes 0.4 unit off each side;
- with use_property_split, the label column is 40 % of the width
  (UI_ITEM_PROP_SEP_DIVIDE), right-aligned text with no padding of its own,
  the value column the other 60 %; a boolean's text sits beside its checkbox
  in the value column, a column's heading in the label column;
- a row shares its width among its items in proportion to what each needs
  (Blender's ui_item_fit), so it fits exactly when their needs add up to no
  more than the row's width; an expanded enum is such a row, one item each;
- a button or label needs its text's width, 0.8 unit of padding (0.4 each
  side, UI_TEXT_MARGIN_X) and 1 unit per icon; a checkbox its text and 1 unit;
  a dropdown its text and 1 unit (arrow and margins), for every item it can
  show, not only the current one.

A unit is 20 px × the UI scale. The widths and margins were measured on the
screenshot of Blender 3.4 at the default width, where the model finds exactly
the texts that were cut before they were fixed ("Audio File" and "Sound
Strip" in the Source row, "a2b / Rigify Metarig" in the Bone Map menu,
"Propose" beside Load and Save, "Smoothing (Hz)", the last bake's first line)
and none of those that were whole ("Start Frame", "Bake Every Sound Strip",
the checkboxes); see test_ui_window.py."""
import blf
import bpy

LABEL_SHARE = 0.4  # UI_ITEM_PROP_SEP_DIVIDE
PADDING_UNITS = 0.8
BOX_MARGIN_UNITS = 0.4
PANEL_MARGINS_UNITS = 2.55


class Fit:
    """What one panel's texts need against what they get."""

    def __init__(self, unit, font_size):
        self.unit = unit
        self.font_size = font_size
        self.cut = []  # (panel, text, needed px, available px)
        self.checked = 0

    def text_width(self, text):
        try:
            blf.size(0, self.font_size)
        except TypeError:  # Blender 3.4 still wants the dpi
            blf.size(0, self.font_size, 72)
        return blf.dimensions(0, text)[0]

    def need(self, text, icons=0, padding=PADDING_UNITS):
        return (self.text_width(text) if text else 0) + icons * self.unit + (padding * self.unit if text else 0)

    def check(self, panel, texts, needs, width):
        """A run of items sharing `width` (one item: a button or a label)."""
        self.checked += len(texts)
        if sum(needs) > width + 0.5:
            self.cut.append((panel, " | ".join(texts), round(sum(needs)), round(width)))


class Layout:
    """The stand-in for bpy.types.UILayout: lays out and measures instead of drawing."""

    def __init__(self, fit, panel, width, split=False):
        self.fit, self.panel, self.width = fit, panel, width
        self.use_property_split = split
        self.use_property_decorate = False
        self.enabled = True
        self.active = True
        self.alert = False
        self.heading = ""

    # Containers.
    def column(self, heading="", align=False):
        inner = Layout(self.fit, self.panel, self.width, self.use_property_split)
        inner.heading = heading
        return inner

    def box(self):
        return Layout(self.fit, self.panel, self.width - 2 * BOX_MARGIN_UNITS * self.fit.unit, self.use_property_split)

    def row(self, align=False, heading=""):
        return Row(self.fit, self.panel, self.width, self.use_property_split)

    # Items.
    def label(self, text="", icon="NONE"):
        self._button([text], [self.fit.need(text, icon != "NONE")])

    def operator(self, idname, text=None, icon="NONE", **_):
        module, name = idname.split(".")
        if text is None:
            text = getattr(getattr(bpy.ops, module), name).get_rna_type().name
        self._button([text], [self.fit.need(text, icon != "NONE")])

    def prop_search(self, data, prop, search_data, search_prop, text=None, **_):
        self.prop(data, prop, text=text)

    def prop(self, data, name, text=None, expand=False, icon="NONE", **_):
        rna = data.bl_rna.properties[name]
        label = rna.name if text is None else text
        checkbox = rna.type == "BOOLEAN"
        enum = rna.type == "ENUM" and not rna.is_enum_flag
        value_width = self.width
        if self.use_property_split and not checkbox:
            if label:
                self.fit.check(self.panel, [label], [self.fit.need(label, padding=0)], LABEL_SHARE * self.width)
            value_width = (1 - LABEL_SHARE) * self.width
        elif self.use_property_split:  # a checkbox: its heading left, its text right of it
            if self.heading:
                self.fit.check(self.panel, [self.heading], [self.fit.need(self.heading, padding=0)],
                               LABEL_SHARE * self.width)
                self.heading = ""  # only the column's first row carries it
            value_width = (1 - LABEL_SHARE) * self.width
        items = [(item.name, item.icon != "NONE") for item in rna.enum_items] if enum else []
        if checkbox:
            self._button([label], [self.fit.need(label, 1, padding=0)], value_width)
        elif enum and expand:
            self._button([n for n, _ in items], [self.fit.need(n, i) for n, i in items], value_width)
        elif enum:  # a dropdown shows one item at a time, with its arrow
            for item_name, item_icon in items:
                self.fit.check(self.panel, [item_name], [self.fit.need(item_name, 1 + item_icon, padding=0)],
                               value_width)
        elif not self.use_property_split and label:  # a field that shows "Label: value"; the value is the user's
            self._button([label + ":"], [self.fit.need(label + ":")], value_width)

    def _button(self, texts, needs, width=None):
        self.fit.check(self.panel, texts, needs, self.width if width is None else width)


class Row(Layout):
    """A row: its items share its width (collected, then checked as one run)."""

    def __init__(self, fit, panel, width, split):
        super().__init__(fit, panel, width, split)
        self.texts, self.needs = [], []

    def _button(self, texts, needs, width=None):
        if width is not None and width < self.width:  # a property-split item: its label took its share already
            self.texts += texts
            self.needs += [n * self.width / width for n in needs]
        else:
            self.texts += texts
            self.needs += needs
        self.fit.check_later.append(self)

    def checked_run(self):
        return self.texts, self.needs, self.width


class FakePanel:
    def __init__(self, layout):
        self.layout = layout


def check_panels(context, region, panel_classes):
    """[(panel, text, needed px, available px)] for every text of the panels that does not fit the
    region's width, and how many texts were measured. Draws each panel class with its current settings."""
    scale = context.preferences.system.ui_scale
    unit = 20 * scale
    font_size = context.preferences.ui_styles[0].widget.points * scale
    fit = Fit(unit, font_size)
    fit.check_later = []
    width = region.width - PANEL_MARGINS_UNITS * unit
    for cls in panel_classes:
        layout = Layout(fit, cls.bl_idname, width)
        if hasattr(cls, "draw_header"):
            header = Layout(fit, cls.bl_idname + " header", width)
            cls.draw_header(FakePanel(header), context)
        draw = getattr(cls.draw, "_draw_funcs", [cls.draw])[0]  # the panel's own, not functions appended to it
        draw(FakePanel(layout), context)
    for row in dict.fromkeys(fit.check_later):
        texts, needs, row_width = row.checked_run()
        fit.check(row.panel, texts, needs, row_width)
    return fit.cut, fit.checked, width
