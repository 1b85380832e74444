// The page's files, built into the program: the page and its script (web/), and Debian's
// Chart.js and three.js (libjs-chart.js, libjs-three), found by CMake at configure time. The
// bytes are included by the assembler (.incbin), so the program serves and inlines them without
// reading any file at run time (CMake makes this file depend on them: OBJECT_DEPENDS).
#include "bpe/dashboard/page.hpp"

#define BPE_STR2(x) #x
#define BPE_STR(x) BPE_STR2(x)
#define BPE_INCBIN(name, file)                                             \
  __asm__(".section .rodata\n.global " #name "_begin\n.type " #name        \
          "_begin, @object\n.balign 16\n" #name "_begin:\n.incbin \"" file \
          "\"\n"                                                           \
          ".global " #name "_end\n.type " #name "_end, @object\n" #name    \
          "_end:\n.byte 0\n.previous\n");                                  \
  extern "C" const char name##_begin[];                                    \
  extern "C" const char name##_end[];

BPE_INCBIN(bpe_asset_page, BPE_STR(BPE_ASSET_PAGE))
BPE_INCBIN(bpe_asset_script, BPE_STR(BPE_ASSET_SCRIPT))
BPE_INCBIN(bpe_asset_chart, BPE_STR(BPE_ASSET_CHART))
BPE_INCBIN(bpe_asset_three, BPE_STR(BPE_ASSET_THREE))

namespace bpe::dashboard {

namespace {
std::string_view bytes(const char* b, const char* e) {
  return {b, static_cast<std::size_t>(e - b)};
}
}  // namespace

const std::vector<Asset>& assets() {
  static const std::vector<Asset> all = {
      {"/", "text/html; charset=utf-8", bytes(bpe_asset_page_begin, bpe_asset_page_end)},
      {"/assets/three.min.js", "text/javascript",
       bytes(bpe_asset_three_begin, bpe_asset_three_end)},
      {"/assets/chart.min.js", "text/javascript",
       bytes(bpe_asset_chart_begin, bpe_asset_chart_end)},
      {"/assets/formation.js", "text/javascript",
       bytes(bpe_asset_script_begin, bpe_asset_script_end)},
  };
  return all;
}

}  // namespace bpe::dashboard
