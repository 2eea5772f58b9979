// The native wormgear C API from C++: a RAII model handle, errors as exceptions,
// one simulated interval and two bifurcation points.
//
//   c++ -std=c++17 -Wall -Wextra -Werror -Iinclude examples/cpp/native.cpp
//       -Ltarget/release -lwormgear -Wl,-rpath,target/release -o native
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "wormgear.h"

namespace wg {

struct Error : std::runtime_error {
    WgStatus status;
    Error(WgStatus s, const std::string &what) : std::runtime_error(what), status(s) {}
};

inline void check(WgStatus s) {
    if (s != WG_STATUS_OK) throw Error(s, std::string(wg_status_name(s)) + ": " + wg_last_error());
}

class Model {
  public:
    explicit Model(const WgParams &p) {
        WgModel *m = nullptr;
        check(wg_model_new(&p, nullptr, &m));
        handle_.reset(m);
    }
    void step(double dt) { check(wg_model_step(handle_.get(), dt)); }
    WgOutputs outputs() const {
        WgOutputs o;
        check(wg_model_outputs(handle_.get(), &o));
        return o;
    }

  private:
    struct Free {
        void operator()(WgModel *m) const { wg_model_free(m); }
    };
    std::unique_ptr<WgModel, Free> handle_;
};

inline WgParams defaults() {
    WgParams p;
    check(wg_params_default(&p));
    return p;
}

}  // namespace wg

int main() {
    try {
        WgParams p = wg::defaults();
        wg::Model model(p);
        double sum = 0.0;
        const int steps = 2000;
        for (int k = 0; k < steps; k++) {
            model.step(1e-5);
            sum += model.outputs().mesh_force;
        }
        const WgOutputs o = model.outputs();
        std::printf("t = %.5f s: mesh force %.1f N, dynamic factor %.4f, contact %d, impacts %llu\n", o.time,
                    o.mesh_force, o.dynamic_factor, o.contact_state, (unsigned long long)o.impact_count);
        std::printf("mean mesh force: %.1f N (static %.1f N)\n", sum / steps, o.static_mesh_force);

        for (double omega : {0.3, 1.2}) {
            std::vector<double> xn(100), xn_dot(100);
            WgPointSummary s;
            wg::check(wg_bifurcation_point(&p, omega, 200, 100, xn.data(), xn_dot.data(), xn.size(), &s));
            std::printf("omega %.2f: period %u, impacts/period %.2f, xn in [%.4f, %.4f]\n", omega, s.period,
                        s.impacts_drive_per_period + s.impacts_back_per_period, s.xn_min, s.xn_max);
        }

        WgParams bad = p;
        bad.worm_mass = -1.0;
        try {
            wg::Model broken(bad);
            std::printf("error: a negative mass was accepted\n");
            return 1;
        } catch (const wg::Error &e) {
            std::printf("rejected as expected: %s\n", e.what());
        }
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
