// cal.json (docs/outputs.md): parse_calibration. Whatever the bytes, it
// refuses with std::runtime_error or returns curves whose steps ascend
// without overlap, with rising probabilities, and that encode to bytes it
// reads back to the same bytes.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"
#include "graspmap/plan/calibration.hpp"

using namespace graspmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Calibration c;
  try {
    c = parse_calibration(text, "fuzz.json");
  } catch (const std::runtime_error&) {
    return 0;
  }
  for (const CalibrationCurve& k : c.curves) {
    if (k.steps.empty()) fuzz::broken("an accepted curve has no steps");
    for (size_t s = 0; s < k.steps.size(); ++s) {
      const sim::CalibrationStep& st = k.steps[s];
      if (st.trials == 0 || st.successes > st.trials || !(st.score_lo <= st.score_hi))
        fuzz::broken("an accepted step has impossible counts or range");
      if (s && !(k.steps[s - 1].score_hi < st.score_lo)) fuzz::broken("accepted steps overlap");
    }
  }
  const std::string bytes = encode_calibration(c);
  try {
    if (encode_calibration(parse_calibration(bytes, "re-encoded")) != bytes)
      fuzz::broken("an accepted cal.json does not round-trip");
  } catch (const std::runtime_error& e) {
    fuzz::broken(std::string("a re-encoded cal.json is refused: ") + e.what());
  }
  return 0;
}
