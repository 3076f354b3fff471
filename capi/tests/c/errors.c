/*
 * The C ABI's error paths, from C: each bad call returns its status, names what failed in the
 * handle's last error or the caller's buffer, and leaves its outputs untouched.
 *
 *   errors BROKEN_MODEL.toml MISSING_PATH
 *
 * BROKEN_MODEL.toml has a negative link length on leg 1. Prints each failed check and exits 1
 * when there is one.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pardyn.h"

static int failures = 0;

#define CHECK(cond, what)                                                    \
    do {                                                                     \
        if (!(cond)) {                                                       \
            fprintf(stderr, "FAILED line %d: %s (%s)\n", __LINE__, what, #cond); \
            failures++;                                                      \
        }                                                                    \
    } while (0)

static int contains(const char *s, const char *part) { return s && strstr(s, part) != NULL; }

int main(int argc, char **argv) {
    if (argc != 3) return 2;
    char error[256];
    PardynModel *model = NULL;

    /* Making a model. */
    CHECK(pardyn_model_from_file(argv[2], &model, error, sizeof error) == PARDYN_STATUS_MODEL_FILE,
          "a missing file is MODEL_FILE");
    CHECK(contains(error, argv[2]), "the message names the missing file");
    CHECK(model == NULL, "no handle for a failed load");
    CHECK(pardyn_model_from_file(argv[1], &model, error, sizeof error) == PARDYN_STATUS_INVALID_MODEL,
          "a negative link length is INVALID_MODEL");
    CHECK(contains(error, "link_length") && contains(error, argv[1]), "the message names the key and the file");
    CHECK(pardyn_model_from_toml("[mechanism\n", &model, error, sizeof error) == PARDYN_STATUS_MODEL_FILE,
          "text that is not TOML is MODEL_FILE");
    CHECK(pardyn_model_preset("no-such-preset", &model, error, sizeof error) == PARDYN_STATUS_INVALID_ARGUMENT,
          "an unknown preset is INVALID_ARGUMENT");
    CHECK(contains(error, "no-such-preset"), "the message names the preset");
    char tiny[8];
    memset(tiny, 'x', sizeof tiny);
    CHECK(pardyn_model_preset("no-such-preset", &model, tiny, sizeof tiny) == PARDYN_STATUS_INVALID_ARGUMENT,
          "a short buffer still gets the status");
    CHECK(tiny[7] == '\0' && strlen(tiny) == 7, "the message is cut to the buffer with its NUL");
    CHECK(pardyn_model_preset("rcid", NULL, error, sizeof error) == PARDYN_STATUS_NULL_ARGUMENT,
          "a NULL handle address is NULL_ARGUMENT");
    CHECK(pardyn_model_preset(NULL, &model, NULL, 0) == PARDYN_STATUS_NULL_ARGUMENT,
          "a NULL name is NULL_ARGUMENT, with no buffer");
    CHECK(pardyn_model_from_toml("\xff\xfe", &model, error, sizeof error) == PARDYN_STATUS_INVALID_ARGUMENT,
          "text that is not UTF-8 is INVALID_ARGUMENT");
    CHECK(pardyn_model_preset("rcid", &model, error, sizeof error) == PARDYN_STATUS_OK && model != NULL,
          "the RCID preset loads");
    if (!model) return 1;
    CHECK(strcmp(pardyn_model_last_error(model), "") == 0, "a new handle has no error");

    PardynModelInfo info;
    CHECK(pardyn_model_info(model, &info) == PARDYN_STATUS_OK, "info");
    CHECK(info.kind == PARDYN_LEG_KIND_PUS && info.stroke_max[0] == 0.07, "the RCID is a 6-PUS of 70 mm strokes");

    /* Kinematics. */
    double q[6], x[6];
    const double sentinel = 12345.0;
    for (int i = 0; i < 6; i++) q[i] = sentinel;
    double beyond[6];
    memcpy(beyond, info.home, sizeof beyond);
    beyond[2] += 0.2; /* 20 cm above home: every link short of its slider */
    int s = pardyn_inverse_kinematics(model, beyond, q);
    CHECK(s == PARDYN_STATUS_UNREACHABLE || s == PARDYN_STATUS_OUTSIDE_STROKE, "a pose far above home is refused");
    CHECK(contains(pardyn_model_last_error(model), "leg"), "the message names the leg");
    CHECK(q[0] == sentinel && q[5] == sentinel, "the output is untouched on an error");
    memcpy(beyond, info.home, sizeof beyond);
    beyond[2] -= 0.05; /* 5 cm down: the sliders below their stroke start */
    CHECK(pardyn_inverse_kinematics(model, beyond, q) == PARDYN_STATUS_OUTSIDE_STROKE, "outside the stroke");
    CHECK(contains(pardyn_model_last_error(model), "stroke"), "the message says stroke");
    double nan_pose[6];
    memcpy(nan_pose, info.home, sizeof nan_pose);
    nan_pose[3] = NAN;
    CHECK(pardyn_inverse_kinematics(model, nan_pose, q) == PARDYN_STATUS_NON_FINITE, "a NaN pose is NON_FINITE");
    CHECK(pardyn_inverse_kinematics(model, NULL, q) == PARDYN_STATUS_NULL_ARGUMENT, "a NULL pose");
    CHECK(contains(pardyn_model_last_error(model), "`x`"), "the message names the NULL argument");
    CHECK(pardyn_inverse_kinematics(model, info.home, NULL) == PARDYN_STATUS_NULL_ARGUMENT, "a NULL output");
    CHECK(pardyn_inverse_kinematics(NULL, info.home, q) == PARDYN_STATUS_NULL_ARGUMENT, "a NULL handle");
    CHECK(pardyn_model_last_error(NULL) == NULL, "a NULL handle has no message");
    CHECK(pardyn_inverse_kinematics(model, info.home, q) == PARDYN_STATUS_OK, "home is reachable");
    CHECK(strcmp(pardyn_model_last_error(model), "") == 0, "a success clears the last error");
    /* An output may be its own input. */
    double in_place[6];
    memcpy(in_place, q, sizeof in_place);
    CHECK(pardyn_forward_kinematics(model, in_place, NULL, in_place) == PARDYN_STATUS_OK, "FK in place");
    CHECK(fabs(in_place[2] - info.home[2]) < 1e-12, "FK in place gives home back");
    double long_legs[6];
    for (int i = 0; i < 6; i++) long_legs[i] = 0.5;
    CHECK(pardyn_forward_kinematics(model, long_legs, NULL, x) == PARDYN_STATUS_OUTSIDE_STROKE,
          "actuator positions beyond the strokes are refused");

    /* Dynamics. */
    double zero[6] = {0, 0, 0, 0, 0, 0}, tau[6], acc[6];
    CHECK(pardyn_inverse_dynamics(model, info.home, zero, zero, NULL, tau) == PARDYN_STATUS_OK, "ID at rest");
    CHECK(fabs(tau[0] - 2.943) < 1e-9, "the paper's 2.943 N per actuator at home at rest");
    double huge[6] = {0, 0, 1e200, 0, 0, 0};
    CHECK(pardyn_inverse_dynamics(model, info.home, huge, zero, NULL, tau) == PARDYN_STATUS_OVERFLOW,
          "a rate of 1e200 overflows");
    CHECK(pardyn_forward_dynamics(model, info.home, zero, tau, NULL, NULL) == PARDYN_STATUS_NULL_ARGUMENT,
          "FD with a NULL output");
    CHECK(pardyn_forward_dynamics(model, info.home, zero, tau, zero, acc) == PARDYN_STATUS_OK, "FD");
    double j_e[36];
    CHECK(pardyn_jacobians(model, info.home, NULL, j_e) == PARDYN_STATUS_OK, "J_E alone");

    /* Controllers. */
    PardynController *control = NULL;
    CHECK(pardyn_controller_new(model, 7, NULL, &control) == PARDYN_STATUS_INVALID_ARGUMENT && control == NULL,
          "kind 7 is no controller");
    CHECK(contains(pardyn_model_last_error(model), "kind"), "the message names the kind");
    PardynGains gains = {0};
    gains.kp = -1.0;
    gains.set = PARDYN_GAIN_KP;
    CHECK(pardyn_controller_new(model, PARDYN_CONTROLLER_KIND_ACTUATOR_PD, &gains, &control) ==
              PARDYN_STATUS_INVALID_ARGUMENT,
          "a negative gain");
    CHECK(contains(pardyn_model_last_error(model), "kp"), "the message names the gain");
    gains.set = PARDYN_GAIN_STIFFNESS;
    gains.stiffness = 10.0;
    CHECK(pardyn_controller_new(model, PARDYN_CONTROLLER_KIND_COMPUTED_TORQUE, &gains, &control) ==
              PARDYN_STATUS_INVALID_ARGUMENT,
          "a gain the controller does not take");
    gains.set = PARDYN_GAIN_KP | PARDYN_GAIN_KD;
    gains.kp = 100.0;
    gains.kd = 20.0;
    CHECK(pardyn_controller_new(model, PARDYN_CONTROLLER_KIND_COMPUTED_TORQUE, &gains, &control) ==
              PARDYN_STATUS_OK && control != NULL,
          "computed torque");
    double ref[6];
    memcpy(ref, info.home, sizeof ref);
    ref[2] += 0.001; /* 1 mm above: kp * 1 mm of acceleration upwards */
    CHECK(pardyn_controller_step(control, 0.0, info.home, zero, ref, zero, zero, NULL, tau) == PARDYN_STATUS_OK,
          "a step");
    CHECK(tau[0] > 2.943, "a reference above pushes up");
    CHECK(pardyn_controller_step(control, NAN, info.home, zero, ref, zero, zero, NULL, tau) ==
              PARDYN_STATUS_NON_FINITE,
          "a NaN time");
    CHECK(contains(pardyn_controller_last_error(control), "`t`"), "the controller's message names t");
    CHECK(pardyn_controller_step(control, 0.0, info.home, NULL, ref, zero, zero, NULL, tau) ==
              PARDYN_STATUS_NULL_ARGUMENT,
          "a NULL rate");
    CHECK(pardyn_controller_step(NULL, 0.0, info.home, zero, ref, zero, zero, NULL, tau) ==
              PARDYN_STATUS_NULL_ARGUMENT,
          "a NULL controller");
    pardyn_controller_free(control);
    pardyn_controller_free(NULL);

    /* Clones are independent handles. */
    PardynModel *copy = NULL;
    CHECK(pardyn_model_clone(model, &copy) == PARDYN_STATUS_OK && copy != NULL, "clone");
    pardyn_model_free(model);
    CHECK(pardyn_inverse_dynamics(copy, info.home, zero, zero, NULL, tau) == PARDYN_STATUS_OK &&
              fabs(tau[0] - 2.943) < 1e-9,
          "the clone outlives its source");
    pardyn_model_free(copy);
    pardyn_model_free(NULL);

    CHECK(strcmp(pardyn_status_name(PARDYN_STATUS_OUTSIDE_STROKE), "outside the stroke") == 0, "status names");
    CHECK(strcmp(pardyn_status_name(99), "an unknown status") == 0, "an unknown status value");
    CHECK(strlen(pardyn_version()) > 0, "a version");
    if (failures) fprintf(stderr, "%d checks failed\n", failures);
    return failures ? 1 : 0;
}
