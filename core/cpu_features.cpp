#include "core/cpu_features.hpp"

#include <fstream>
#include <sstream>

#include "core/error.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#endif

namespace meshlm {

namespace {

#if defined(__x86_64__) || defined(__i386__)
// The state components the OS saves on a context switch (XCR0): a unit
// whose registers it does not save cannot be used, whatever cpuid says.
unsigned long long xcr0() {
  unsigned int eax = 0, edx = 0;
  __asm__ volatile("xgetbv" : "=a"(eax), "=d"(edx) : "c"(0));
  return (static_cast<unsigned long long>(edx) << 32) | eax;
}
#endif

std::string read_model_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? "" : line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "";
}

CpuFeatures detect() {
  CpuFeatures f;
  f.model_name = read_model_name();
#if defined(__x86_64__) || defined(__i386__)
  unsigned int a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return f;
  const bool osxsave = (c >> 27) & 1;
  f.fma = (c >> 12) & 1;
  if (!osxsave) return f;
  const unsigned long long xcr = xcr0();
  const bool avx_state = (xcr & 0x6) == 0x6;          // SSE and AVX registers
  const bool avx512_state = (xcr & 0xe6) == 0xe6;     // and opmask, ZMM halves
  const bool amx_state = (xcr & 0x60000) == 0x60000;  // tile config and data
  if (__get_cpuid_max(0, nullptr) < 7) return f;
  __cpuid_count(7, 0, a, b, c, d);
  f.avx2 = avx_state && ((b >> 5) & 1);
  f.avx512f = avx512_state && ((b >> 16) & 1);
  f.amx_bf16 = amx_state && ((d >> 22) & 1);
  const unsigned int max_sub = a;
  if (max_sub >= 1) {
    __cpuid_count(7, 1, a, b, c, d);
    f.avx512_bf16 = avx512_state && ((a >> 5) & 1);
  }
  f.fma = f.fma && avx_state;
#endif
  return f;
}

}  // namespace

std::string CpuFeatures::flags() const {
  std::string s;
  const auto add = [&s](bool on, const char* name) {
    if (on) s += (s.empty() ? "" : " ") + std::string(name);
  };
  add(avx2, "avx2");
  add(fma, "fma");
  add(avx512f, "avx512f");
  add(avx512_bf16, "avx512_bf16");
  add(amx_bf16, "amx_bf16");
  return s.empty() ? "none of avx2 fma avx512f avx512_bf16 amx_bf16" : s;
}

const CpuFeatures& cpu_features() {
  static const CpuFeatures features = detect();
  return features;
}

std::string resolve_precision(const std::string& precision, const std::string& key) {
  if (precision == "auto") return cpu_features().native_bf16() ? "bfloat16" : "float32";
  MESHLM_CHECK(precision == "float32" || precision == "bfloat16",
               key << " must be auto, float32 or bfloat16, got '" << precision << "'");
  return precision;
}

std::string bfloat16_warning(const std::string& key) {
  if (cpu_features().native_bf16()) return "";
  return "warning: " + key + " bfloat16 on a CPU without bfloat16 arithmetic (" + cpu_features().flags() +
         "; no AMX or AVX512_BF16): measured 22x slower than float32 on such a CPU (docs/benchmarks.md); "
         "auto chooses float32 here";
}

}  // namespace meshlm
