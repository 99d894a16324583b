// The call sequence of a ros2_control controller's update() around the fuzzy-PI contact
// controller, as plain C++17 against fuzzy_pi.hpp. ROS 2 cannot be built on the machines this
// project is tested on, so the ros2_control types are stood in for by the small structs below;
// in a real controller they are the force_torque_sensor semantic component's state interfaces,
// the sensor frame's orientation from TF (or the robot's forward kinematics), and the pose
// command interfaces. tests/embedding_examples.rs compiles this file and runs it against a spring.
#include "fuzzy_pi.hpp"

#include <cstdio>

namespace example {

// Stand-ins for what ros2_control hands the controller (not the real API).
enum class return_type { OK, ERROR };
struct SensorState {  // force_torque_sensor: force.{x,y,z} (N), torque.{x,y,z} (N m), sensor frame
  fpi::Wrench raw;
  fpi::Quaternion sensor_in_base;  // w, x, y, z; base Z up
};
struct PoseCommand {  // the TCP setpoint sent on, in the base frame: metres and radians
  double offset_m[3];
  double offset_rad[3];
};

class ContactController {
 public:
  // on_configure(): parameters -> objects. Every construction can be refused; check it here,
  // outside the real-time loop.
  ContactController(const FpiToolLoad &tool, double rate_hz)
      : conditioner_(tool, 30.0, rate_hz),
        wrench_(axes(), config()) {}

  bool configured() const { return conditioner_ && wrench_; }

  // on_activate(): the tool held still out of contact; tare over 0.2 s of samples.
  return_type on_activate(double rate_hz) {
    return conditioner_.tare(static_cast<std::uint32_t>(0.2 * rate_hz)) == fpi::Status::ok
               ? return_type::OK
               : return_type::ERROR;
  }

  // update(): once per control period, in this order.
  return_type update(const SensorState &in, PoseCommand &out) {
    // 1. Condition: gravity of tool + payload removed for this orientation, bias, sign, low-pass.
    auto f = conditioner_.push(in.raw, in.sensor_in_base);
    if (!f) return fail(f.status);
    if (conditioner_.taring()) return return_type::OK;  // nothing to control until tared
    // 2. Control: the wrench controller's correction, mm along and degrees about the axes of
    //    the frame the wrench is in (here the sensor frame, tool pointing down).
    auto step = wrench_.step(f.value);
    if (!step) return fail(step.status);
    // 3. Command: units of the command interface (m, rad), added to the nominal setpoint.
    for (int i = 0; i < 3; ++i) {
      out.offset_m[i] = step.value.correction[i] * 1e-3;
      out.offset_rad[i] = step.value.correction[3 + i] * 3.14159265358979323846 / 180.0;
    }
    return return_type::OK;
  }

 private:
  // On an error code: keep the last good command (the robot holds where it is), report, and
  // return ERROR, which makes the controller manager deactivate the controller. A non-finite
  // sample is a sensor fault; FPI_ERR_UNINITIALISED or FPI_ERR_PANIC is a bug.
  return_type fail(fpi::Status s) {
    std::fprintf(stderr, "contact controller: %s\n", fpi::name(s));
    return return_type::ERROR;
  }

  static std::array<fpi::Controller, FPI_AXES> axes() {
    const FpiGains force{0.05, 0.1, 0.02}, torque{0.5, 1.0, 0.02};
    const FpiLimits mm{0.05, -20.0, 20.0}, deg{0.05, -5.0, 5.0};
    auto f = fpi::Controller::fuzzy_pi(fpi::Rules::table_1, fpi::Defuzz::singleton, force, mm);
    auto t = fpi::Controller::fuzzy_pi(fpi::Rules::table_1, fpi::Defuzz::singleton, torque, deg);
    return {f, f, f, t, t, t};
  }
  static std::array<FpiAxisConfig, FPI_AXES> config() {
    std::array<FpiAxisConfig, FPI_AXES> c{};
    c[2] = FpiAxisConfig{1, 5.0, 0.1};  // hold 5 N along the tool axis; the others free
    return c;
  }

  fpi::Conditioner conditioner_;
  fpi::WrenchController wrench_;
};

}  // namespace example

// A stand-in for the controller manager: 1 kHz, a 0.8 kg tool pointing down, pressed on by a
// 2 N/mm surface it reaches after the tare.
int main() {
  const double rate_hz = 1000.0, g = 9.80665;
  example::ContactController c(FpiToolLoad{0.8, {0.0, 0.0, 0.05}}, rate_hz);
  if (!c.configured() || c.on_activate(rate_hz) != example::return_type::OK) return 1;
  example::PoseCommand cmd{};
  double press_mm = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const double contact_n = k < 300 ? 0.0 : 2.0 * press_mm;
    example::SensorState s{{0.0, 0.0, 0.8 * g - contact_n, 0.0, 0.0, 0.0}, {0.0, 1.0, 0.0, 0.0}};
    if (c.update(s, cmd) != example::return_type::OK) return 1;
    if (k >= 300) press_mm = cmd.offset_m[2] * 1e3;
  }
  std::printf("contact force %.2f N\n", 2.0 * press_mm);
  return (2.0 * press_mm > 4.5 && 2.0 * press_mm < 5.5) ? 0 : 1;
}
