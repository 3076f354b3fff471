// Kinematics and dynamics round trips from C++ through pardyn.hpp.
//
//   round_trip MODEL TRAJECTORY.csv > round_trip.csv
//
// For each row of a trajectory (pardyn's columns t, x..phi, dx..dphi, ddx..ddphi): forward
// kinematics of the inverse kinematics (from the previous row's pose, as a loop tracks it), the
// actuator rates J_E xdot, forward dynamics under the inverse dynamics' forces, and a computed-
// torque step with the state on the reference. Writes t, x..phi, dl1..dl6, ddx..ddphi, and
// tau1..tau6 with 17 significant digits.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "pardyn.hpp"

int main(int argc, char **argv) {
    if (argc != 3) {
        std::cerr << "usage: " << argv[0] << " MODEL TRAJECTORY.csv\n";
        return 2;
    }
    try {
        const pardyn::Model model = pardyn::Model::from_file(argv[1]);
        pardyn::Controller control(model, PARDYN_CONTROLLER_KIND_COMPUTED_TORQUE);
        std::ifstream in(argv[2]);
        std::string line;
        if (!std::getline(in, line) || line.rfind("t,x,y,z,psi,theta,phi,dx,", 0) != 0) {
            std::cerr << argv[2] << ": the header is not pardyn's trajectory columns\n";
            return 1;
        }
        std::printf("t,x,y,z,psi,theta,phi,dl1,dl2,dl3,dl4,dl5,dl6,ddx,ddy,ddz,ddpsi,ddtheta,ddphi,"
                    "tau1,tau2,tau3,tau4,tau5,tau6\n");
        pardyn::Vec6 previous{};
        bool first = true;
        for (long row = 2; std::getline(in, line); row++) {
            std::vector<double> v;
            std::stringstream fields(line);
            for (std::string f; std::getline(fields, f, ',');) v.push_back(std::stod(f));
            if (v.size() != 19) {
                std::cerr << argv[2] << ": line " << row << ": " << v.size() << " fields, 19 expected\n";
                return 1;
            }
            pardyn::Vec6 x, x_dot, x_ddot;
            for (int i = 0; i < 6; i++) {
                x[i] = v[1 + i];
                x_dot[i] = v[7 + i];
                x_ddot[i] = v[13 + i];
            }
            const pardyn::Vec6 q = model.inverse_kinematics(x);
            const pardyn::Vec6 x_fk = model.forward_kinematics(q, first ? nullptr : &previous);
            previous = x_fk;
            first = false;
            const auto [j_c, j_e] = model.jacobians(x);
            (void)j_c;
            pardyn::Vec6 q_dot{};
            for (int r = 0; r < 6; r++)
                for (int c = 0; c < 6; c++) q_dot[r] += j_e[6 * r + c] * x_dot[c];
            const pardyn::Vec6 tau = model.inverse_dynamics(x, x_dot, x_ddot);
            const pardyn::Vec6 x_ddot_fd = model.forward_dynamics(x, x_dot, tau);
            const pardyn::Vec6 tau_ct = control.step(v[0], x, x_dot, x, x_dot, x_ddot);
            std::printf("%.17g", v[0]);
            for (const pardyn::Vec6 *a : {&x_fk, &std::as_const(q_dot), &x_ddot_fd, &tau_ct})
                for (double e : *a) std::printf(",%.17g", e);
            std::printf("\n");
        }
    } catch (const pardyn::Error &e) {
        std::cerr << "pardyn: " << e.what() << " (" << pardyn_status_name(e.status()) << ")\n";
        return 1;
    } catch (const std::exception &e) {
        std::cerr << e.what() << "\n";
        return 1;
    }
    return 0;
}
