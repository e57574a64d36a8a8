// Output names from patterns: {stem} and the frame's run of #, expanded once.

#include <catch2/catch.hpp>

#include "penumbra/error.h"
#include "penumbra/output_pattern.h"

using namespace penumbra;

TEST_CASE("a pattern takes the stem and the frame once, never what it put in", "[output]") {
  CHECK(expand_output_pattern("thumbs/{stem}_####.png", "bunny", 7) == "thumbs/bunny_0007.png");
  CHECK(expand_output_pattern("{stem}/{stem}.exr", "a", std::nullopt) == "a/a.exr");
  // A stem that holds the placeholders is a name, not a pattern.
  CHECK(expand_output_pattern("out/{stem}.exr", "{stem}", std::nullopt) == "out/{stem}.exr");
  CHECK(expand_output_pattern("out/##_{stem}.exr", "h#", 1) == "out/01_h#.exr");
  // The last run of # is the frame's; the others stay; a negative frame keeps its padding.
  CHECK(expand_output_pattern("a#b###.exr", std::nullopt, -5) == "a#b-005.exr");
  CHECK(expand_output_pattern("x_#.exr", std::nullopt, 123) == "x_123.exr");
  // Without frames, # is a character.
  CHECK(expand_output_pattern("x_#.exr", "s", std::nullopt) == "x_#.exr");
  CHECK_THROWS_AS(expand_output_pattern("x_#.exr", std::nullopt, int64_t(1) << 40), InputError);
}

TEST_CASE("a stem that could leave the pattern's directory is refused", "[output]") {
  CHECK(output_stem("meshes/bunny.obj") == "bunny");
  CHECK(output_stem("a.b.c") == "a.b");
  CHECK(output_stem("{stem}.obj") == "{stem}");
  CHECK_THROWS_WITH(output_stem("...obj"), Catch::Contains("its stem '..' cannot name an output"));
  CHECK_THROWS_AS(output_stem("dir/"), InputError);
}
