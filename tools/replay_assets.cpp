// The files a replay page inlines, compiled into the binary (GNU as .incbin) so that a replay is
// self-contained and `safehands replay` needs nothing at run time: three.js and its
// OrbitControls (Debian's libjs-three, MIT licence, whose notice goes into every page) and our
// viewer page.
#include "tools/replay.hpp"

#define SAFEHANDS_INCBIN(name, file)                                                    \
  __asm__(".section .rodata\n.global " #name "_begin\n.type " #name "_begin, @object\n" \
          ".balign 16\n" #name "_begin:\n.incbin \"" file "\"\n.global " #name "_end\n" #name "_end:\n.byte 0\n.previous\n")

SAFEHANDS_INCBIN(safehands_three_js, SAFEHANDS_THREE_JS);
SAFEHANDS_INCBIN(safehands_orbit_controls_js, SAFEHANDS_ORBIT_CONTROLS_JS);
SAFEHANDS_INCBIN(safehands_three_license, SAFEHANDS_THREE_LICENSE);
SAFEHANDS_INCBIN(safehands_replay_viewer, SAFEHANDS_REPLAY_VIEWER);

extern "C" const char safehands_three_js_begin[], safehands_three_js_end[];
extern "C" const char safehands_orbit_controls_js_begin[], safehands_orbit_controls_js_end[];
extern "C" const char safehands_three_license_begin[], safehands_three_license_end[];
extern "C" const char safehands_replay_viewer_begin[], safehands_replay_viewer_end[];

namespace safehands::tools {

std::string_view replay_asset(ReplayAsset a) {
  switch (a) {
    case ReplayAsset::kThreeJs: return {safehands_three_js_begin, size_t(safehands_three_js_end - safehands_three_js_begin)};
    case ReplayAsset::kOrbitControls:
      return {safehands_orbit_controls_js_begin, size_t(safehands_orbit_controls_js_end - safehands_orbit_controls_js_begin)};
    case ReplayAsset::kThreeLicense:
      return {safehands_three_license_begin, size_t(safehands_three_license_end - safehands_three_license_begin)};
    case ReplayAsset::kViewer:
      return {safehands_replay_viewer_begin, size_t(safehands_replay_viewer_end - safehands_replay_viewer_begin)};
  }
  return {};
}

}  // namespace safehands::tools
