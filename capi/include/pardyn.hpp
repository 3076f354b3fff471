// pardyn.hpp: a small C++17 RAII wrapper over pardyn's C ABI (pardyn.h). Handles free
// themselves; an error is a pardyn::Error exception with the status and the message (the leg,
// the key, the value). Link as for pardyn.h.
#ifndef PARDYN_HPP
#define PARDYN_HPP

#include <array>
#include <memory>
#include <stdexcept>
#include <string>

#include "pardyn.h"

namespace pardyn {

using Vec6 = std::array<double, 6>;
using Mat6 = std::array<double, 36>;  // row-major

// A failed call: what() is the message, status() the PardynStatus.
class Error : public std::runtime_error {
public:
    Error(PardynStatus status, const std::string &message)
        : std::runtime_error(message), status_(status) {}
    PardynStatus status() const noexcept { return status_; }

private:
    PardynStatus status_;
};

class Controller;

// A validated, immutable model. Movable, not copyable: clone() gives another thread its own.
class Model {
public:
    // A model file, or preset:NAME.
    static Model from_file(const std::string &path) {
        return make([&](PardynModel **m, char *e, size_t n) { return pardyn_model_from_file(path.c_str(), m, e, n); });
    }
    static Model from_toml(const std::string &text) {
        return make([&](PardynModel **m, char *e, size_t n) { return pardyn_model_from_toml(text.c_str(), m, e, n); });
    }
    static Model preset(const std::string &name) {
        return make([&](PardynModel **m, char *e, size_t n) { return pardyn_model_preset(name.c_str(), m, e, n); });
    }

    Model clone() const {
        PardynModel *copy = nullptr;
        PardynStatus s = pardyn_model_clone(handle_.get(), &copy);
        if (s != PARDYN_STATUS_OK) throw Error(s, pardyn_status_name(s));
        return Model(copy);
    }

    PardynModelInfo info() const {
        PardynModelInfo i;
        check(pardyn_model_info(handle_.get(), &i));
        return i;
    }
    Vec6 inverse_kinematics(const Vec6 &x) const {
        Vec6 q;
        check(pardyn_inverse_kinematics(handle_.get(), x.data(), q.data()));
        return q;
    }
    // From the guess (the previous pose in a loop); from home without one.
    Vec6 forward_kinematics(const Vec6 &q, const Vec6 *guess = nullptr) const {
        Vec6 x;
        check(pardyn_forward_kinematics(handle_.get(), q.data(), guess ? guess->data() : nullptr, x.data()));
        return x;
    }
    // J_C and J_E at x, row-major.
    std::pair<Mat6, Mat6> jacobians(const Vec6 &x) const {
        Mat6 j_c, j_e;
        check(pardyn_jacobians(handle_.get(), x.data(), j_c.data(), j_e.data()));
        return {j_c, j_e};
    }
    Vec6 inverse_dynamics(const Vec6 &x, const Vec6 &x_dot, const Vec6 &x_ddot, const Vec6 *wrench = nullptr) const {
        Vec6 tau;
        check(pardyn_inverse_dynamics(handle_.get(), x.data(), x_dot.data(), x_ddot.data(),
                                      wrench ? wrench->data() : nullptr, tau.data()));
        return tau;
    }
    Vec6 forward_dynamics(const Vec6 &x, const Vec6 &x_dot, const Vec6 &tau, const Vec6 *wrench = nullptr) const {
        Vec6 x_ddot;
        check(pardyn_forward_dynamics(handle_.get(), x.data(), x_dot.data(), tau.data(),
                                      wrench ? wrench->data() : nullptr, x_ddot.data()));
        return x_ddot;
    }

private:
    friend class Controller;
    struct Free {
        void operator()(PardynModel *m) const noexcept { pardyn_model_free(m); }
    };
    explicit Model(PardynModel *m) : handle_(m) {}
    template <class F> static Model make(F f) {
        char message[1024] = "";
        PardynModel *m = nullptr;
        PardynStatus s = f(&m, message, sizeof message);
        if (s != PARDYN_STATUS_OK) throw Error(s, message);
        return Model(m);
    }
    // The handle's last error belongs to the handle, so const calls still record it.
    void check(PardynStatus s) const {
        if (s != PARDYN_STATUS_OK) throw Error(s, pardyn_model_last_error(handle_.get()));
    }
    std::unique_ptr<PardynModel, Free> handle_;
};

// One of the library's control laws, with its own copy of the model.
class Controller {
public:
    Controller(const Model &model, PardynControllerKind kind, const PardynGains *gains = nullptr) {
        PardynController *c = nullptr;
        model.check(pardyn_controller_new(model.handle_.get(), kind, gains, &c));
        handle_.reset(c);
    }
    // τ at time t from the measured state, the reference and the measured wrench.
    Vec6 step(double t, const Vec6 &x, const Vec6 &x_dot, const Vec6 &x_ref, const Vec6 &x_dot_ref,
              const Vec6 &x_ddot_ref, const Vec6 *wrench = nullptr) {
        Vec6 tau;
        PardynStatus s = pardyn_controller_step(handle_.get(), t, x.data(), x_dot.data(), x_ref.data(),
                                                x_dot_ref.data(), x_ddot_ref.data(),
                                                wrench ? wrench->data() : nullptr, tau.data());
        if (s != PARDYN_STATUS_OK) throw Error(s, pardyn_controller_last_error(handle_.get()));
        return tau;
    }

private:
    struct Free {
        void operator()(PardynController *c) const noexcept { pardyn_controller_free(c); }
    };
    std::unique_ptr<PardynController, Free> handle_;
};

}  // namespace pardyn

#endif  // PARDYN_HPP
