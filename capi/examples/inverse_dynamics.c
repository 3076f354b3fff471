/*
 * Inverse kinematics and inverse dynamics of a trajectory file from C.
 *
 *   inverse_dynamics MODEL TRAJECTORY.csv > forces.csv
 *
 * MODEL is a model file or preset:NAME; the trajectory has pardyn's columns t, x..phi, dx..dphi,
 * ddx..ddphi (`pardyn trajectory` writes them). Writes t, tau1..tau6 (N) and l1..l6 (m), as
 * `pardyn inverse-dynamics` does, with 17 significant digits (the doubles exactly).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pardyn.h"

enum { COLUMNS = 19 };

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s MODEL TRAJECTORY.csv\n", argv[0]);
        return 2;
    }
    char error[512];
    PardynModel *model = NULL;
    if (pardyn_model_from_file(argv[1], &model, error, sizeof error) != PARDYN_STATUS_OK) {
        fprintf(stderr, "%s\n", error);
        return 1;
    }
    FILE *in = fopen(argv[2], "r");
    if (!in) {
        perror(argv[2]);
        pardyn_model_free(model);
        return 1;
    }
    char line[4096];
    if (!fgets(line, sizeof line, in) || strncmp(line, "t,x,y,z,psi,theta,phi,dx,", 25) != 0) {
        fprintf(stderr, "%s: the header is not pardyn's trajectory columns\n", argv[2]);
        fclose(in);
        pardyn_model_free(model);
        return 1;
    }
    printf("t,tau1,tau2,tau3,tau4,tau5,tau6,l1,l2,l3,l4,l5,l6\n");
    int status = 0;
    for (long row = 2; fgets(line, sizeof line, in); row++) {
        double v[COLUMNS];
        char *p = line;
        for (int k = 0; k < COLUMNS; k++) {
            char *end;
            v[k] = strtod(p, &end);
            if (end == p) {
                fprintf(stderr, "%s: line %ld: column %d is not a number\n", argv[2], row, k + 1);
                status = 1;
                goto done;
            }
            p = (*end == ',') ? end + 1 : end;
        }
        const double *x = v + 1, *x_dot = v + 7, *x_ddot = v + 13;
        double tau[6], q[6];
        if (pardyn_inverse_dynamics(model, x, x_dot, x_ddot, NULL, tau) != PARDYN_STATUS_OK ||
            pardyn_inverse_kinematics(model, x, q) != PARDYN_STATUS_OK) {
            fprintf(stderr, "%s: line %ld: %s\n", argv[2], row, pardyn_model_last_error(model));
            status = 1;
            goto done;
        }
        printf("%.17g", v[0]);
        for (int i = 0; i < 6; i++) printf(",%.17g", tau[i]);
        for (int i = 0; i < 6; i++) printf(",%.17g", q[i]);
        printf("\n");
    }
done:
    fclose(in);
    pardyn_model_free(model);
    return status;
}
