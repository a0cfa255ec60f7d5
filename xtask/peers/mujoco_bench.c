// MuJoCo peer for `cargo xtask bench-robots` (the MJCF table): nanoseconds per call of
// `mj_forward` and `mj_fwdAcceleration` on one MJCF model, timed in C against the MuJoCo
// library of the pip `mujoco` wheel.
//
// Usage: mujoco_bench MODEL.xml            prints the model's layout:
//          {"version", "nq", "nv", "nu", "joints": [{"name", "type", "qposadr", "dofadr"}]}
//        mujoco_bench MODEL.xml STATES     times the model at the states of the file STATES:
//          a line `states K`, K lines `qpos (nq values) qvel (nv values)`, a line `ctrl (nu values)`
//
// Built by the xtask with cc -O2 against the wheel's headers (mujoco/include) and its
// libmujoco.so.<version>, linked by its path with an rpath (the wheel has no unversioned
// library).
//
// Everything that is not smooth dynamics is off, as in the MJCF tests' peer
// (crates/multibody/tests/peers/mujoco_dynamics.py): no fluid forces (density, viscosity and
// wind 0), no gravity compensation, ctrl not clamped (mjDSBL_CLAMPCTRL); sensors are off too
// (mjDSBL_SENSOR: they do not change the accelerations). Two settings of the constraints:
//   "contacts off":    mjDSBL_CONTACT, joint limits (and any other constraint) stay on, so a
//                      state beyond a joint's range has constraint rows and runs the solver;
//   "constraints off": mjDSBL_CONSTRAINT, no constraint rows at all (qacc = M⁻¹ qfrc_smooth).
// mj_forward: each call first copies the next state's qpos and qvel into the mjData (ctrl is
// the same at every state), then runs the whole forward pass. mj_fwdAcceleration: after one
// mj_forward at the first state (constraints off), its repeated calls: qfrc_smooth = passive −
// bias + applied + actuator forces and qacc_smooth = M⁻¹ qfrc_smooth by the factorization of M
// that mj_forward left. The time per call is the median over 5 batches of about 0.1 s each; one
// entry of every result goes into a checksum that is printed, so no call can be dropped.
//
// Timing prints {"version", "nq", "nv", "nu", "forward_contact_ns", "forward_constraint_ns",
// "fwdacc_ns", "nefc_contact_max", "qacc" (mj_forward's qacc at the first state, constraints
// off), "qacc_contact" (the same, contacts off), "checksum"}; a failure prints
// {"error": message} and exits with status 1.

#define _POSIX_C_SOURCE 199309L
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
  struct timespec a;
  clock_gettime(CLOCK_MONOTONIC, &a);
  return a.tv_sec + 1e-9 * a.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  double d = *(const double *)a - *(const double *)b;
  return (d > 0) - (d < 0);
}

static void fail(const char *msg) {
  printf("{\"error\": \"");
  for (const char *c = msg; *c; c++) putchar(*c == '"' || *c == '\\' ? '\'' : *c == '\n' ? ' ' : *c);
  printf("\"}\n");
  exit(1);
}

// The timed call: `call(i)` for i = 0, 1, ...
typedef void (*call_fn)(long i);

// Median ns per call of `call` over 5 batches of about 0.1 s.
static double ns_per_call(call_fn call) {
  long calib = 0;
  const double start = now();
  while (now() - start < 0.02) {
    for (int k = 0; k < 16; k++) call(calib + k);
    calib += 16;
  }
  long n = (long)(0.1 / ((now() - start) / calib));
  if (n < 1) n = 1;
  double times[5];
  for (int b = 0; b < 5; b++) {
    const double a = now();
    for (long i = 0; i < n; i++) call(i);
    times[b] = (now() - a) / n * 1e9;
  }
  qsort(times, 5, sizeof times[0], cmp);
  return times[2];
}

static mjModel *m;
static mjData *d;
static int n_states;
static mjtNum *qpos, *qvel;
static double checksum;

static void set_state(int k) {
  mju_copy(d->qpos, qpos + (size_t)k * m->nq, (int)m->nq);
  mju_copy(d->qvel, qvel + (size_t)k * m->nv, (int)m->nv);
}

static void forward(long i) {
  set_state((int)(i % n_states));
  mj_forward(m, d);
  checksum += d->qacc[0];
}

static void fwd_acceleration(long i) {
  (void)i;
  mj_fwdAcceleration(m, d);
  checksum += d->qacc_smooth[0];
}

static void print_array(const char *key, const mjtNum *v, int n) {
  printf(", \"%s\": [", key);
  for (int k = 0; k < n; k++) printf(k ? ", %.17e" : "%.17e", v[k]);
  printf("]");
}

static const char *joint_type(int t) {
  switch (t) {
    case mjJNT_FREE: return "free";
    case mjJNT_BALL: return "ball";
    case mjJNT_SLIDE: return "slide";
    case mjJNT_HINGE: return "hinge";
    default: return "?";
  }
}

static void describe(void) {
  printf("{\"version\": \"%s\", \"nq\": %lld, \"nv\": %lld, \"nu\": %lld, \"joints\": [", mj_versionString(),
         (long long)m->nq, (long long)m->nv, (long long)m->nu);
  for (int j = 0; j < m->njnt; j++) {
    const char *name = mj_id2name(m, mjOBJ_JOINT, j);
    printf("%s{\"name\": \"", j ? ", " : "");
    for (const char *c = name ? name : ""; *c; c++) putchar(*c == '"' || *c == '\\' ? '_' : *c);
    printf("\", \"type\": \"%s\", \"qposadr\": %d, \"dofadr\": %d}", joint_type(m->jnt_type[j]),
           (int)m->jnt_qposadr[j], (int)m->jnt_dofadr[j]);
  }
  printf("]}\n");
}

static int read_numbers(FILE *f, mjtNum *v, long n) {
  for (long k = 0; k < n; k++) {
    if (fscanf(f, "%lf", &v[k]) != 1) return 0;
  }
  return 1;
}

int main(int argc, char **argv) {
  if (argc != 2 && argc != 3) fail("usage: mujoco_bench MODEL.xml [STATES]");
  if (mj_version() != mjVERSION_HEADER) fail("the MuJoCo library is not the version of its headers");
  char err[1000] = "";
  m = mj_loadXML(argv[1], NULL, err, sizeof err);
  if (!m) fail(err);
  if (argc == 2) {
    describe();
    return 0;
  }
  m->opt.density = 0.0;
  m->opt.viscosity = 0.0;
  for (int k = 0; k < 3; k++) m->opt.wind[k] = 0.0;
  for (int b = 0; b < m->nbody; b++) m->body_gravcomp[b] = 0.0;
  const int base = mjDSBL_CLAMPCTRL | mjDSBL_SENSOR;
  const int contacts_off = m->opt.disableflags | base | mjDSBL_CONTACT;
  const int constraints_off = m->opt.disableflags | base | mjDSBL_CONSTRAINT;

  FILE *f = fopen(argv[2], "r");
  if (!f) fail("cannot open the states file");
  if (fscanf(f, " states %d", &n_states) != 1 || n_states < 1) fail("states file: no `states K` line");
  qpos = malloc(sizeof(mjtNum) * m->nq * n_states);
  qvel = malloc(sizeof(mjtNum) * m->nv * n_states);
  d = mj_makeData(m);
  if (!qpos || !qvel || !d) fail("out of memory");
  for (int k = 0; k < n_states; k++) {
    if (!read_numbers(f, qpos + (size_t)k * m->nq, m->nq) || !read_numbers(f, qvel + (size_t)k * m->nv, m->nv)) {
      fail("states file: too few numbers in a state");
    }
  }
  mjtNum *ctrl = malloc(sizeof(mjtNum) * (m->nu + 1));
  if (!ctrl) fail("out of memory");
  if (fscanf(f, " ctrl") != 0 || !read_numbers(f, ctrl, m->nu)) fail("states file: no `ctrl` line");
  fclose(f);
  mju_copy(d->ctrl, ctrl, (int)m->nu);

  mjtNum *qacc = malloc(sizeof(mjtNum) * m->nv);
  mjtNum *qacc_contact = malloc(sizeof(mjtNum) * m->nv);
  if (!qacc || !qacc_contact) fail("out of memory");

  // Contacts off: the constraint rows at the states, the first state's qacc, the timing.
  m->opt.disableflags = contacts_off;
  int nefc_max = 0;
  for (int k = 0; k < n_states; k++) {
    set_state(k);
    mj_forward(m, d);
    if (d->nefc > nefc_max) nefc_max = (int)d->nefc;
  }
  set_state(0);
  mj_forward(m, d);
  mju_copy(qacc_contact, d->qacc, (int)m->nv);
  const double forward_contact = ns_per_call(forward);

  // Constraints off: the first state's qacc, the timing.
  m->opt.disableflags = constraints_off;
  mj_resetData(m, d);
  mju_copy(d->ctrl, ctrl, (int)m->nu);
  set_state(0);
  mj_forward(m, d);
  mju_copy(qacc, d->qacc, (int)m->nv);
  const double forward_constraint = ns_per_call(forward);

  // mj_fwdAcceleration at the first state after one mj_forward there.
  set_state(0);
  mj_forward(m, d);
  const double fwdacc = ns_per_call(fwd_acceleration);

  printf("{\"version\": \"%s\", \"nq\": %lld, \"nv\": %lld, \"nu\": %lld", mj_versionString(), (long long)m->nq,
         (long long)m->nv, (long long)m->nu);
  printf(", \"forward_contact_ns\": %.6e, \"forward_constraint_ns\": %.6e, \"fwdacc_ns\": %.6e", forward_contact,
         forward_constraint, fwdacc);
  printf(", \"nefc_contact_max\": %d", nefc_max);
  print_array("qacc", qacc, (int)m->nv);
  print_array("qacc_contact", qacc_contact, (int)m->nv);
  printf(", \"checksum\": %.17e}\n", checksum);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
