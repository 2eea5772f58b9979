// A drivetrain host on the native API, without FMI: the worm gear (shaft-angle mode) coupled
// step by step to a DC motor with a PI speed controller and a load behind a coupling, both
// written here in C++ with the parameters of Motor.fmu and Load.fmu (examples/drivetrain).
//
//   c++ -std=c++17 -Wall -Wextra -Werror -Iinclude examples/cpp/drivetrain.cpp
//       -Ltarget/release -lwormgear -Wl,-rpath,target/release -o drivetrain
//
// Each step: the gear takes the motor's and the load's torques (wg_model_set_inputs), steps,
// and hands back its shaft speeds (WgOutputs), which drive the motor and the load over the
// same step. It prints the steady-state speed ratio and torque balance, as the SSP run does.
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "wormgear.h"

namespace {

void check(WgStatus s) {
    if (s != WG_STATUS_OK) throw std::runtime_error(std::string(wg_status_name(s)) + ": " + wg_last_error());
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kRpm = 2 * kPi / 60;

// The DC motor of Motor.fmu: L di/dt = u - R i - k w, u = clamp(Kp e + Ki z), dz/dt = e.
struct Motor {
    double R = 3.31, L = 0.0408, k = 2.42, u_max = 500, kp = 4, ki = 80;
    double i = 0, z = 0;
    void start(double speed, double torque) {
        i = torque / k;
        z = (R * i + k * speed) / ki;
    }
    double voltage(double e, double zz, bool *saturated) const {
        const double raw = kp * e + ki * zz;
        const double u = std::fmax(-u_max, std::fmin(u_max, raw));
        *saturated = u != raw;
        return u;
    }
    // Advances by h with the shaft speed w held (RK4 substeps of a twentieth of L/R at most).
    void step(double h, double w, double setpoint) {
        const int n = (int)std::ceil(h / (L / R / 20));
        const double dt = h / n;
        for (int s = 0; s < n; s++) {
            auto f = [&](double ii, double zz, double *di, double *dz) {
                const double e = setpoint - w;
                bool sat;
                const double u = voltage(e, zz, &sat);
                *di = (u - R * ii - k * w) / L;
                *dz = (sat && std::signbit(u) == std::signbit(e)) ? 0.0 : e;
            };
            double a1, b1, a2, b2, a3, b3, a4, b4;
            f(i, z, &a1, &b1);
            f(i + dt / 2 * a1, z + dt / 2 * b1, &a2, &b2);
            f(i + dt / 2 * a2, z + dt / 2 * b2, &a3, &b3);
            f(i + dt * a3, z + dt * b3, &a4, &b4);
            i += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
            z += dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
        }
    }
    double torque() const { return k * i; }
};

// The load of Load.fmu: a coupling (k, c) to an inertia J with drag c1 w + c2 w|w|.
struct Load {
    double J = 2, c1 = 10, c2 = 1.19, k = 2e4, c = 40;
    double twist = 0, w = 0, w_in = 0;
    double drag(double v) const { return c1 * v + c2 * v * std::fabs(v); }
    void start(double speed) {
        w = w_in = speed;
        twist = drag(speed) / k;
    }
    double torque() const { return k * twist + c * (w_in - w); }
    void step(double h, double speed_in) {
        w_in = speed_in;
        const double period = 2 * kPi * std::sqrt(J / k);
        const int n = (int)std::ceil(h / std::fmin(period / 50, J / c / 10));
        const double dt = h / n;
        for (int s = 0; s < n; s++) {
            auto f = [&](double th, double v, double *dth, double *dv) {
                *dth = w_in - v;
                *dv = (k * th + c * (w_in - v) - drag(v)) / J;
            };
            double a1, b1, a2, b2, a3, b3, a4, b4;
            f(twist, w, &a1, &b1);
            f(twist + dt / 2 * a1, w + dt / 2 * b1, &a2, &b2);
            f(twist + dt / 2 * a2, w + dt / 2 * b2, &a3, &b3);
            f(twist + dt * a3, w + dt * b3, &a4, &b4);
            twist += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
            w += dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
        }
    }
};

struct Free {
    void operator()(WgModel *m) const { wg_model_free(m); }
};

}  // namespace

int main() {
    try {
        const double speed = 1500 * kRpm, ratio = 3.0 / 37.0;
        WgParams p;
        check(wg_params_default(&p));
        p.excitation_mode = 2;              // the mesh phase follows the worm's angle
        p.initial_worm_speed = speed;
        p.worm_inertia = 2.9e-4 + 0.033;    // the motor's rotor turns with the worm
        Load load;
        load.start(speed * ratio);
        Motor motor;
        motor.start(speed, load.torque() * ratio);
        p.input_torque = motor.torque();
        p.load_torque = load.torque();
        WgModel *raw = nullptr;
        check(wg_model_new(&p, nullptr, &raw));
        std::unique_ptr<WgModel, Free> gear(raw);

        const double h = 1e-4;
        WgOutputs o;
        check(wg_model_outputs(gear.get(), &o));
        // Whole mesh periods of the steady state: from the first mesh-phase wrap after 0.2 s
        // to the last before 0.6 s (the transmission error's ripple then cancels).
        double t_a = -1, worm_a = 0, wheel_a = 0, t_b = 0, worm_b = 0, wheel_b = 0;
        double motor_sum = 0, load_sum = 0;
        long samples = 0;
        double phase = o.mesh_phase;
        for (int k = 0; k < 6000; k++) {
            const WgInputs in = {motor.torque(), load.torque(), p.worm_speed};
            check(wg_model_set_inputs(gear.get(), &in));
            motor.step(h, o.worm_shaft_speed, speed);
            load.step(h, o.wheel_shaft_speed);
            check(wg_model_step(gear.get(), h));
            check(wg_model_outputs(gear.get(), &o));
            const bool wrapped = o.mesh_phase < phase;
            phase = o.mesh_phase;
            if (o.time > 0.2 && wrapped) {
                if (t_a < 0) {
                    t_a = o.time, worm_a = o.worm_shaft_angle, wheel_a = o.wheel_shaft_angle;
                } else {
                    t_b = o.time, worm_b = o.worm_shaft_angle, wheel_b = o.wheel_shaft_angle;
                }
            }
            if (t_a >= 0) {
                motor_sum += motor.torque();
                load_sum += load.torque();
                samples++;
            }
        }
        const double worm_speed = (worm_b - worm_a) / (t_b - t_a);
        const double wheel_speed = (wheel_b - wheel_a) / (t_b - t_a);
        std::printf("steady state over %.3f s: worm %.6f rad/s, wheel %.6f rad/s\n", t_b - t_a, worm_speed,
                    wheel_speed);
        std::printf("speed ratio error: %.3e (wheel / (worm z1/z2) - 1)\n", wheel_speed / (worm_speed * ratio) - 1);
        std::printf("torque balance error: %.3e (motor / (load z1/z2) - 1)\n",
                    motor_sum / (load_sum * ratio) - 1);
        std::printf("impacts: %llu, mesh frequency %.3f rad/s\n", (unsigned long long)o.impact_count,
                    o.mesh_frequency);
        // In shaft-angle mode the speed is a state: a prescribed speed is refused.
        const WgInputs bad = {motor.torque(), load.torque(), 2 * p.worm_speed};
        if (wg_model_set_inputs(gear.get(), &bad) == WG_STATUS_OK) {
            std::printf("error: a prescribed speed was accepted in shaft-angle mode\n");
            return 1;
        }
        std::printf("refused as expected: %s\n", wg_last_error());
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
