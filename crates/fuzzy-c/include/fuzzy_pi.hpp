/* fuzzy-pi C++17 wrapper: header-only, over fuzzy_pi.h. No exceptions are thrown or needed
 * (builds with -fno-exceptions), nothing is allocated: each object holds its C state by value,
 * is initialised by its constructor (RAII; there is nothing to release) and reports a refused
 * construction through status() / operator bool. Calls return fpi::Status, or fpi::Result<T>
 * (a value and a status) where they produce one. Copying an object copies its state (history
 * included). Not thread-safe: one object per thread, as for the C API. */
#ifndef FUZZY_PI_HPP
#define FUZZY_PI_HPP

#include <array>
#include <cstdint>

#include "fuzzy_pi.h"

namespace fpi {

/** A call's outcome: the C status codes. */
enum class Status : FpiStatus {
  ok = FPI_OK,
  not_ready = FPI_NOT_READY,
  null = FPI_ERR_NULL,
  uninitialised = FPI_ERR_UNINITIALISED,
  non_finite = FPI_ERR_NON_FINITE,
  invalid_gain = FPI_ERR_INVALID_GAIN,
  invalid_limit = FPI_ERR_INVALID_LIMIT,
  invalid_argument = FPI_ERR_INVALID_ARGUMENT,
  axis_out_of_range = FPI_ERR_AXIS_OUT_OF_RANGE,
  invalid_orientation = FPI_ERR_INVALID_ORIENTATION,
  panic = FPI_ERR_PANIC,
};

/** The code's constant name ("FPI_OK", "FPI_ERR_NON_FINITE", ...). */
inline const char *name(Status s) noexcept { return fpi_status_name(static_cast<FpiStatus>(s)); }

/** A value and the status of the call that produced it (the value is meaningful only when ok). */
template <class T>
struct Result {
  T value{};
  Status status = Status::ok;
  bool ok() const noexcept { return status == Status::ok; }
  explicit operator bool() const noexcept { return ok(); }
};

enum class Rules : std::uint32_t {
  table_1 = FPI_RULES_TABLE_1,
  macvicar_whelan = FPI_RULES_MACVICAR_WHELAN,
};

enum class Defuzz : std::uint32_t {
  singleton = FPI_DEFUZZ_SINGLETON,
  centroid = FPI_DEFUZZ_CENTROID,
};

using Wrench = std::array<double, FPI_AXES>;
/** Unit quaternion w, x, y, z: the sensor frame in the base frame (base Z up). */
using Quaternion = std::array<double, 4>;

inline Status status_of(FpiStatus s) noexcept { return static_cast<Status>(s); }

/** One axis: fuzzy-PI or PI. */
class Controller {
 public:
  static Controller fuzzy_pi(Rules rules, Defuzz defuzz, const FpiGains &gains,
                             const FpiLimits &limits) noexcept {
    Controller c;
    c.init_ = status_of(fpi_fuzzy_pi_init(&c.c_, static_cast<std::uint32_t>(rules),
                                          static_cast<std::uint32_t>(defuzz), &gains, &limits));
    return c;
  }
  static Controller pi(const FpiGains &gains, const FpiLimits &limits) noexcept {
    Controller c;
    c.init_ = status_of(fpi_pi_init(&c.c_, &gains, &limits));
    return c;
  }
  /** How the construction went. */
  Status status() const noexcept { return init_; }
  explicit operator bool() const noexcept { return init_ == Status::ok; }

  /** One period with error e = setpoint - measurement. */
  Result<FpiStep> step(double e) noexcept {
    Result<FpiStep> r;
    r.status = status_of(fpi_controller_step(&c_, e, &r.value));
    return r;
  }
  Status reset() noexcept { return status_of(fpi_controller_reset(&c_)); }
  Status set_gains(const FpiGains &g) noexcept { return status_of(fpi_controller_set_gains(&c_, &g)); }
  Status set_limits(const FpiLimits &l) noexcept {
    return status_of(fpi_controller_set_limits(&c_, &l));
  }
  Result<double> output() const noexcept {
    Result<double> r;
    r.status = status_of(fpi_controller_output(&c_, &r.value));
    return r;
  }
  const FpiController &raw() const noexcept { return c_; }

 private:
  Controller() noexcept : c_{}, init_(Status::uninitialised) {}
  FpiController c_;
  Status init_;
};

/** Six axes with a selection vector, setpoints and deadbands. */
class WrenchController {
 public:
  WrenchController(const std::array<Controller, FPI_AXES> &axes,
                   const std::array<FpiAxisConfig, FPI_AXES> &config) noexcept
      : w_{} {
    FpiController raw[FPI_AXES];
    for (std::size_t i = 0; i < FPI_AXES; ++i) raw[i] = axes[i].raw();
    init_ = status_of(fpi_wrench_init(&w_, raw, config.data()));
  }
  Status status() const noexcept { return init_; }
  explicit operator bool() const noexcept { return init_ == Status::ok; }

  /** One period on the measured (conditioned) wrench. */
  Result<FpiWrenchStep> step(const Wrench &measured) noexcept {
    Result<FpiWrenchStep> r;
    r.status = status_of(fpi_wrench_step(&w_, measured.data(), &r.value));
    return r;
  }
  Status set_axis(std::uint32_t axis, const FpiAxisConfig &c) noexcept {
    return status_of(fpi_wrench_set_axis(&w_, axis, &c));
  }
  Status set_gains(std::uint32_t axis, const FpiGains &g) noexcept {
    return status_of(fpi_wrench_set_gains(&w_, axis, &g));
  }
  Status set_limits(std::uint32_t axis, const FpiLimits &l) noexcept {
    return status_of(fpi_wrench_set_limits(&w_, axis, &l));
  }
  Status reset() noexcept { return status_of(fpi_wrench_reset(&w_)); }

 private:
  FpiWrench w_;
  Status init_;
};

/** Online contact stiffness: least squares of f = k x + b with forgetting factor lambda. */
class StiffnessEstimator {
 public:
  StiffnessEstimator(double lambda, double k0) noexcept
      : s_{}, init_(status_of(fpi_stiffness_init(&s_, lambda, k0))) {}
  Status status() const noexcept { return init_; }
  explicit operator bool() const noexcept { return init_ == Status::ok; }
  Status update(double x, double f) noexcept { return status_of(fpi_stiffness_update(&s_, x, f)); }
  Result<double> value() const noexcept {
    Result<double> r;
    r.status = status_of(fpi_stiffness_value(&s_, &r.value));
    return r;
  }
  /** The estimate once trustworthy; Status::not_ready before. */
  Result<double> estimate(double min_force_span, std::uint32_t min_samples) const noexcept {
    Result<double> r;
    r.status = status_of(fpi_stiffness_estimate(&s_, min_force_span, min_samples, &r.value));
    return r;
  }

 private:
  FpiStiffnessEstimator s_;
  Status init_;
};

/** Halves the gain factor when the error oscillates. */
class OscillationGuard {
 public:
  OscillationGuard(double hysteresis, std::uint32_t window, std::uint32_t max_flips,
                   double min_factor) noexcept
      : g_{}, init_(status_of(fpi_guard_init(&g_, hysteresis, window, max_flips, min_factor))) {}
  Status status() const noexcept { return init_; }
  explicit operator bool() const noexcept { return init_ == Status::ok; }
  /** One step; value = the gain factor now in force; backed_off set when it was just halved. */
  Result<double> update(double e, bool *backed_off = nullptr) noexcept {
    Result<double> r;
    std::int32_t b = 0;
    r.status = status_of(fpi_guard_update(&g_, e, &b, &r.value));
    if (backed_off) *backed_off = b != 0;
    return r;
  }

 private:
  FpiOscillationGuard g_;
  Status init_;
};

/** Gravity and payload compensation, tare, sign, low-pass. */
class Conditioner {
 public:
  Conditioner(const FpiToolLoad &tool, double lowpass_hz, double sample_hz) noexcept
      : c_{}, init_(status_of(fpi_conditioner_init(&c_, &tool, lowpass_hz, sample_hz))) {}
  Status status() const noexcept { return init_; }
  explicit operator bool() const noexcept { return init_ == Status::ok; }
  Status tare(std::uint32_t samples) noexcept { return status_of(fpi_conditioner_tare(&c_, samples)); }
  bool taring() const noexcept {
    std::int32_t t = 0;
    return fpi_conditioner_taring(&c_, &t) == FPI_OK && t != 0;
  }
  /** The filtered contact wrench for one raw sample at orientation q. */
  Result<Wrench> push(const Wrench &raw, const Quaternion &q) noexcept {
    Result<Wrench> r;
    r.status = status_of(fpi_conditioner_push(&c_, raw.data(), q.data(), r.value.data()));
    return r;
  }
  Status set_tool(const FpiToolLoad &tool) noexcept {
    return status_of(fpi_conditioner_set_tool(&c_, &tool));
  }
  Result<Wrench> bias() const noexcept {
    Result<Wrench> r;
    r.status = status_of(fpi_conditioner_bias(&c_, r.value.data()));
    return r;
  }

 private:
  FpiConditioner c_;
  Status init_;
};

/** The gain schedule's rules (see fuzzy_pi.h). */
struct GainSchedule {
  FpiGainSchedule rules;
  Result<double> step_gain(double k, double period_s, double delay_s) const noexcept {
    Result<double> r;
    r.status = status_of(fpi_schedule_step_gain(&rules, k, period_s, delay_s, &r.value));
    return r;
  }
  static Result<FpiGains> fuzzy_gains(double g, const FpiGains &base, double s0) noexcept {
    Result<FpiGains> r;
    r.status = status_of(fpi_schedule_fuzzy_gains(g, &base, s0, &r.value));
    return r;
  }
  Result<FpiGains> pi_gains(double g, double k, const FpiGains &base) const noexcept {
    Result<FpiGains> r;
    r.status = status_of(fpi_schedule_pi_gains(&rules, g, k, &base, &r.value));
    return r;
  }
};

/** The surface's slope at the origin. */
inline Result<double> origin_slope(Rules rules, Defuzz defuzz) noexcept {
  Result<double> r;
  r.status = status_of(fpi_origin_slope(static_cast<std::uint32_t>(rules),
                                        static_cast<std::uint32_t>(defuzz), &r.value));
  return r;
}

}  // namespace fpi

#endif /* FUZZY_PI_HPP */
