#include "Multiversion.h"

#include <cstdlib>

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace forcechain {

namespace {

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
InstructionSet bestInstructionSet() {
  __builtin_cpu_init();
  // the AVX2 and AVX-512 copies use FMA instructions (Multiversion.h)
  const bool fma = __builtin_cpu_supports("fma");
  if (fma && __builtin_cpu_supports("avx512f")) return InstructionSet::Avx512;
  if (fma && __builtin_cpu_supports("avx2")) return InstructionSet::Avx2;
  return InstructionSet::Sse2;
}
#else
InstructionSet bestInstructionSet() { return InstructionSet::Sse2; }
#endif

bool parseInstructionSet(const std::string& name, InstructionSet& out) {
  if (name == "sse2" || name == "default") out = InstructionSet::Sse2;
  else if (name == "avx2") out = InstructionSet::Avx2;
  else if (name == "avx512f" || name == "avx512") out = InstructionSet::Avx512;
  else return false;
  return true;
}

/// The best the CPU has, lowered by FORCECHAIN_ISA if set to a supported one.
InstructionSet initialInstructionSet() {
  const InstructionSet best = bestInstructionSet();
  InstructionSet wanted;
  const char* env = std::getenv("FORCECHAIN_ISA");
  if (env && parseInstructionSet(env, wanted) && wanted <= best) return wanted;
  return best;
}

InstructionSet g_active = initialInstructionSet();
}  // namespace

InstructionSet activeInstructionSet() { return g_active; }

const char* instructionSetName(InstructionSet isa) {
  switch (isa) {
    case InstructionSet::Avx512: return "avx512f";
    case InstructionSet::Avx2: return "avx2";
    default: return "sse2";
  }
}

bool setInstructionSet(const std::string& name) {
  InstructionSet wanted;
  if (!parseInstructionSet(name, wanted) || wanted > bestInstructionSet()) return false;
  g_active = wanted;
  return true;
}

std::vector<std::string> supportedInstructionSets() {
  std::vector<std::string> out;
  for (int k = 0; k <= static_cast<int>(bestInstructionSet()); ++k)
    out.push_back(instructionSetName(static_cast<InstructionSet>(k)));
  return out;
}

const char* kernelInstructionSet() { return instructionSetName(activeInstructionSet()); }

int engineThreads() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

void setEngineThreads(int n) {
#if defined(_OPENMP)
  omp_set_num_threads(n < 1 ? 1 : n);
#else
  (void)n;
#endif
}

}  // namespace forcechain
