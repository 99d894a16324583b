// The C++17 wrapper, built with -fno-exceptions: a fuzzy-PI and a PI hold 5 N on a spring contact
// (2 N/mm, the measured force one period late), the wrench controller and the C API driven side
// by side must agree bit for bit, refused calls report their status, and the conditioner tares
// and compensates. Prints the closed loop's bits for tests/cpp_wrapper.rs to compare with Rust.
#include "fuzzy_pi.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <limits>

namespace {

int failures = 0;

void check(bool ok, const char *what) {
  if (!ok) {
    std::fprintf(stderr, "FAILED: %s\n", what);
    ++failures;
  }
}

void hex(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  std::printf(" %016" PRIx64, b);
}

constexpr FpiGains kFuzzy{0.05, 0.1, 0.02};
constexpr FpiGains kPi{0.01, 0.002, 0.0};
constexpr FpiLimits kLimits{0.05, -20.0, 20.0};

// Closed loop on a spring: f_k = 2 N/mm * u_{k-1}; the controller sees e = 5 - f.
void spring_loop(fpi::Controller c, const char *label) {
  double u_prev = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double f = 2.0 * u_prev;
    auto s = c.step(5.0 - f);
    check(s.ok(), "step");
    std::printf("%s", label);
    hex(s.value.e);
    hex(s.value.u);
    std::printf("\n");
    u_prev = s.value.u;
  }
  check(u_prev > 2.0 && u_prev < 3.0, "settles near 5 N / 2 N/mm = 2.5 mm");
}

}  // namespace

int main() {
  auto fuzzy = fpi::Controller::fuzzy_pi(fpi::Rules::table_1, fpi::Defuzz::singleton, kFuzzy, kLimits);
  check(static_cast<bool>(fuzzy), "fuzzy-PI constructed");
  spring_loop(fuzzy, "fuzzy");
  auto pi = fpi::Controller::pi(kPi, kLimits);
  check(static_cast<bool>(pi), "PI constructed");
  spring_loop(pi, "pi");

  // The wrapper and the C API on the same inputs: the same bits.
  auto a = fpi::Controller::fuzzy_pi(fpi::Rules::macvicar_whelan, fpi::Defuzz::centroid, kFuzzy, kLimits);
  FpiController b;
  check(fpi_fuzzy_pi_init(&b, FPI_RULES_MACVICAR_WHELAN, FPI_DEFUZZ_CENTROID, &kFuzzy, &kLimits) == FPI_OK,
        "C init");
  for (int k = 0; k < 200; ++k) {
    const double e = 6.0 * ((k * 37) % 101 - 50) / 50.0;
    FpiStep cs;
    check(fpi_controller_step(&b, e, &cs) == FPI_OK, "C step");
    auto ws = a.step(e);
    check(ws.ok() && std::memcmp(&ws.value, &cs, sizeof cs) == 0, "wrapper == C");
  }

  // Refused construction and calls.
  const FpiGains nan_gain{std::numeric_limits<double>::quiet_NaN(), 0.1, 0.02};
  auto bad = fpi::Controller::fuzzy_pi(fpi::Rules::table_1, fpi::Defuzz::singleton, nan_gain, kLimits);
  check(!bad && bad.status() == fpi::Status::invalid_gain, "NaN gain refused");
  check(bad.step(1.0).status == fpi::Status::uninitialised, "a refused object stays unusable");
  auto nan_step = fuzzy.step(std::numeric_limits<double>::infinity());
  check(nan_step.status == fpi::Status::non_finite, "infinite error refused");
  check(std::strcmp(fpi::name(nan_step.status), "FPI_ERR_NON_FINITE") == 0, "status name");

  // Six axes, Fz selected.
  std::array<fpi::Controller, FPI_AXES> axes = {fuzzy, fuzzy, fuzzy, fuzzy, fuzzy, fuzzy};
  std::array<FpiAxisConfig, FPI_AXES> cfg{};
  cfg[2] = FpiAxisConfig{1, 5.0, 0.1};
  fpi::WrenchController w(axes, cfg);
  check(static_cast<bool>(w), "wrench constructed");
  auto ws = w.step(fpi::Wrench{0.3, 0.0, 1.0, 0.0, 0.0, 0.0});
  check(ws.ok() && ws.value.correction[0] == 0.0 && ws.value.correction[2] > 0.0,
        "only Fz corrects, towards the surface");
  check(w.set_axis(6, cfg[2]) == fpi::Status::axis_out_of_range, "axis 6 refused");

  // Conditioning: tare a hanging 0.8 kg tool pointing down, then a 5 N push reads +5 N.
  fpi::Conditioner cond(FpiToolLoad{0.8, {0.0, 0.0, 0.05}}, 100.0, 1000.0);
  check(static_cast<bool>(cond), "conditioner constructed");
  const fpi::Quaternion down{0.0, 1.0, 0.0, 0.0};
  cond.tare(20);
  for (int k = 0; k < 20; ++k) cond.push(fpi::Wrench{0.2, -0.1, 0.8 * 9.80665 + 0.4, 0, 0, 0}, down);
  check(!cond.taring(), "tare done");
  fpi::Result<fpi::Wrench> f;
  for (int k = 0; k < 500; ++k) f = cond.push(fpi::Wrench{0.2, -0.1, 0.8 * 9.80665 + 0.4 - 5.0, 0, 0, 0}, down);
  check(f.ok() && f.value[2] > 4.999 && f.value[2] < 5.001, "5 N push reads +5 N");
  check(cond.push(fpi::Wrench{}, fpi::Quaternion{1.0, 1.0, 0.0, 0.0}).status ==
            fpi::Status::invalid_orientation,
        "non-unit quaternion refused");

  fpi::StiffnessEstimator est(0.99, 1000.0);
  for (int k = 0; k < 50; ++k) est.update(1e-4 * k, 2e4 * 1e-4 * k + 0.5);
  auto kk = est.estimate(0.05, 20);
  check(kk.ok() && kk.value > 1.99e4 && kk.value < 2.01e4, "stiffness 2e4 N/m recovered");
  fpi::OscillationGuard guard(0.1, 100, 4, 0.25);
  bool backed = false;
  for (int k = 0; k < 10 && !backed; ++k) guard.update(k % 2 ? 1.0 : -1.0, &backed);
  check(backed, "an oscillating error backs the gain off");

  if (failures) {
    std::fprintf(stderr, "%d failures\n", failures);
    return 1;
  }
  return 0;
}
