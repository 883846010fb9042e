// The command-line parser of native/cli/args.h: what each command's options
// read, and the one sentence a wrong value gets.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "cli/args.h"
#include "common/error.h"

namespace {

using a2b::InvalidInput;
using a2b::cli::Args;

Args parse(const std::vector<std::string>& argv) { return Args(argv, {"--quiet"}, {"--split", "--fps"}); }

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(Args, ChoiceReturnsTheGivenWordOrTheFallback) {
  EXPECT_EQ(parse({"--split", "test"}).choice("--split", "train", {"train", "test"}), "test");
  EXPECT_EQ(parse({"--split=train"}).choice("--split", "", {"train", "test"}), "train");
  EXPECT_EQ(parse({"x.wav"}).choice("--split", "train", {"train", "test"}), "train");
  EXPECT_EQ(parse({}).choice("--split", "", {"train", "test"}), "");  // absent: no split
}

TEST(Args, ChoiceRefusesAnyOtherWordNamingTheOptionAndTheChoices) {
  EXPECT_EQ(refusal([] { parse({"--split", "val"}).choice("--split", "train", {"train", "test"}); }),
            "option --split: 'val' is not one of train, test");
  EXPECT_EQ(refusal([] { parse({"--split="}).choice("--split", "train", {"train", "test"}); }),
            "option --split: '' is not one of train, test");
  EXPECT_EQ(refusal([] { parse({"--split", "Train"}).choice("--split", "train", {"train", "test"}); }),
            "option --split: 'Train' is not one of train, test");
}

TEST(Args, NumberChecksItsFormAndItsRange) {
  EXPECT_DOUBLE_EQ(parse({"--fps", "30"}).number("--fps", 24, 23.976, 120), 30);
  EXPECT_DOUBLE_EQ(parse({}).number("--fps", 24, 23.976, 120), 24);
  EXPECT_EQ(refusal([] { parse({"--fps", "30x"}).number("--fps", 24, 23.976, 120); }),
            "option --fps: '30x' is not a number");
  EXPECT_EQ(refusal([] { parse({"--fps", "500"}).number("--fps", 24, 23.976, 120); }),
            "option --fps: 500 is outside [23.976, 120]");
}

TEST(Args, UnknownOptionsAndMissingValuesAreRefused) {
  EXPECT_EQ(refusal([] { parse({"--sploot", "x"}); }), "unknown option --sploot");
  EXPECT_EQ(refusal([] { parse({"--fps"}); }), "option --fps needs a value");
  EXPECT_EQ(refusal([] { parse({"--quiet=1"}); }), "unknown option --quiet");  // a flag takes no value
  const Args after_dashes = parse({"--", "--fps"});
  EXPECT_FALSE(after_dashes.has("--fps"));
  ASSERT_EQ(after_dashes.positional().size(), 1u);
  EXPECT_EQ(after_dashes.positional()[0], "--fps");
}

}  // namespace
