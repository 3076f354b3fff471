/* Counting driver for MuJoCo (benches/engines/compare.py): loads an MJCF, reads states written by
 * compare.py and calls one MuJoCo function N times over them, so that the difference between two
 * N counted by valgrind gives MuJoCo's instructions per call.
 *
 *   mujoco_count MODEL.xml STATES.txt inverse|forward|rk4 N
 *
 * STATES.txt: a line "count nq nv nu", then per state qpos (nq values), qvel (nv), qacc (nv) and
 * ctrl (nu), whitespace-separated. inverse: mj_inverse at (qpos, qvel, qacc); forward: mj_forward
 * at (qpos, qvel, ctrl); rk4: one mj_step of 1 ms with MuJoCo's RK4 integrator from (qpos, qvel)
 * under ctrl. Each call starts from its state, copied in (as pardyn's driver passes its state). */
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void fail(const char* what, const char* detail) {
  fprintf(stderr, "mujoco_count: %s%s\n", what, detail ? detail : "");
  exit(2);
}

int main(int argc, char** argv) {
  if (argc != 5) fail("usage: mujoco_count MODEL.xml STATES.txt inverse|forward|rk4 N", NULL);
  char error[1000] = "";
  mjModel* m = mj_loadXML(argv[1], NULL, error, sizeof error);
  if (!m) fail("cannot load the model: ", error);
  /* The states ask for forces beyond the exported ratings: the dynamics is compared, unclamped. */
  for (int i = 0; i < m->nu; i++) m->actuator_ctrllimited[i] = 0;
  FILE* f = fopen(argv[2], "r");
  if (!f) fail("cannot open ", argv[2]);
  int count, nq, nv, nu;
  if (fscanf(f, "%d %d %d %d", &count, &nq, &nv, &nu) != 4 || count < 1) fail("bad header in ", argv[2]);
  if (nq != m->nq || nv != m->nv || nu != m->nu) fail("the states do not fit the model: ", argv[2]);
  int width = nq + 2 * nv + nu;
  double* s = malloc(sizeof(double) * (size_t)count * (size_t)width);
  if (!s) fail("out of memory", NULL);
  for (int k = 0; k < count * width; k++)
    if (fscanf(f, "%lf", &s[k]) != 1) fail("short states file ", argv[2]);
  fclose(f);
  const char* call = argv[3];
  int which = !strcmp(call, "inverse") ? 0 : !strcmp(call, "forward") ? 1 : !strcmp(call, "rk4") ? 2 : -1;
  if (which < 0) fail("unknown call ", call);
  long n = atol(argv[4]);
  if (which == 2) {
    m->opt.integrator = mjINT_RK4;
    m->opt.timestep = 1e-3;
  }
  mjData* d = mj_makeData(m);
  double sum = 0.0;
  int k = 0;
  for (long c = 0; c < n; c++) {
    k = k + 1 == count ? 0 : k + 1;
    const double* st = s + (size_t)k * (size_t)width;
    memcpy(d->qpos, st, sizeof(double) * (size_t)nq);
    memcpy(d->qvel, st + nq, sizeof(double) * (size_t)nv);
    if (which == 0) {
      memcpy(d->qacc, st + nq + nv, sizeof(double) * (size_t)nv);
      mj_inverse(m, d);
      sum += d->qfrc_inverse[0];
    } else {
      memcpy(d->ctrl, st + nq + 2 * nv, sizeof(double) * (size_t)nu);
      d->time = 0.0;
      if (which == 1) {
        mj_forward(m, d);
        sum += d->qacc[0];
      } else {
        mj_step(m, d);
        sum += d->qpos[0];
      }
    }
  }
  printf("%g\n", sum);
  mj_deleteData(d);
  mj_deleteModel(m);
  free(s);
  return 0;
}
