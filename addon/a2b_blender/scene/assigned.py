"""An object's assigned Action as it was before a bake (the Action, its slot,
its fake user, whether the object had animation data at all), to put back
when the bake fails: one home for the armature's and the props'."""


class AssignedAction:
    def __init__(self, obj):
        data = obj.animation_data
        self.had_animation_data = data is not None
        self.action = data.action if data is not None else None
        self.slot = getattr(data, "action_slot", None) if data is not None else None
        self.fake_user = self.action.use_fake_user if self.action is not None else None

    def restore(self, obj):
        if not self.had_animation_data:
            obj.animation_data_clear()
        elif obj.animation_data.action != self.action:
            obj.animation_data.action = self.action
            if self.slot is not None:
                obj.animation_data.action_slot = self.slot
        if self.action is not None:
            self.action.use_fake_user = self.fake_user
