/* The reduced model's discrete algorithm (simulate/rom/_step.py) in C: the Python ROM's fast
 * path (through ctypes) and the FMU's model (simulate/rom/_fmu.py) are this file.
 *
 * Parameters: one flat array P, laid out as simulate/rom/_compiled.py's LAYOUT says (sizes first, then
 * the scalars, then the matrices row-major). Work: WORK_SIZE(r, nr) doubles, owned by the caller.
 * Friction: Marklund (2008) Eq. 7.1 with the coefficients a1..a9 at P[I_MU..] (parameters like
 * the matrices, so that one reduced model runs every material and fluid); the flow: Eq. A.12 through the
 * interface (the axisymmetric model's) or Eq. E.12 along the grooves (the sector's,
 * simulate/rom/_sector.py).
 */
#include <math.h>
#include <string.h>

#define RPM (60.0 / (2.0 * 3.14159265358979323846))

/* I_FLOW: 0 no flow, 1 Eq. A.12, 2 the grooves' Eq. E.12 */
enum { I_R, I_NR, I_K, I_QREF, I_AREA, I_IFACES, I_COPIES, I_TAU, I_HOT, I_FLOW,
       I_A12, /* a..e, Q_tot */
       I_GROOVE = I_A12 + 6, /* depth, r_mid, rho_ref, rho_40, expansion, eta_40, beta */
       I_MU = I_GROOVE + 7, I_MATRICES = I_MU + 9 };

typedef struct {
    int r, nr, k;
    const double *A, *B, *N, *Nu, *Cy, *Dy, *doil, *project, *radius, *area, *w, *cg;
} Rom;

static Rom rom_view(const double *P) {
    Rom m;
    m.r = (int)P[I_R];
    m.nr = (int)P[I_NR];
    m.k = (int)P[I_K];
    const double *x = P + I_MATRICES;
    int r = m.r, nr = m.nr, k1 = m.k + 1;
    m.A = x; x += r * r;
    m.B = x; x += r * k1;
    m.N = x; x += r * r;
    m.Nu = x; x += r * k1;
    m.Cy = x; x += (nr + 1) * r;
    m.Dy = x; x += (nr + 1) * nr;
    m.doil = x; x += nr + 1;
    m.project = x; x += m.k * nr;
    m.radius = x; x += nr;
    m.area = x; x += nr;
    m.w = x; x += nr;
    m.cg = x;
    return m;
}

/* the work array: the two step matrices' inverses, the states, the interface and the scratch */
#define W_INV1(m) 0
#define W_INV2(m) ((m).r * (m).r)
#define W_Z(m) (2 * (m).r * (m).r)
#define W_ZP(m) (W_Z(m) + (m).r)
#define W_C(m) (W_ZP(m) + (m).r)
#define W_CP(m) (W_C(m) + (m).nr)
#define W_Q(m) (W_CP(m) + (m).nr)
#define W_U(m) (W_Q(m) + (m).nr)
#define W_RHS(m) (W_U(m) + (m).k + 1)
#define W_TMP(m) (W_RHS(m) + (m).r)
#define W_READ(m) (W_TMP(m) + (m).r * (m).r + (m).nr)   /* a matrix copy, or est[nr] */
#define W_STEP(m) (W_READ(m) + 1)
#define W_DT(m) (W_STEP(m) + 1)
#define W_OIL0(m) (W_DT(m) + 1)

int rom_work_size(const double *P) {
    Rom m = rom_view(P);
    return W_OIL0(m) + 1;
}

/* Gauss-Jordan with partial pivoting: inv = M^-1 (M is r x r, destroyed); 0, or -1 if singular */
static int invert(double *M, double *inv, int r) {
    for (int i = 0; i < r; i++)
        for (int j = 0; j < r; j++) inv[i * r + j] = (i == j);
    for (int c = 0; c < r; c++) {
        int p = c;
        for (int i = c + 1; i < r; i++)
            if (fabs(M[i * r + c]) > fabs(M[p * r + c])) p = i;
        if (M[p * r + c] == 0.0) return -1;
        if (p != c)
            for (int j = 0; j < r; j++) {
                double t = M[c * r + j]; M[c * r + j] = M[p * r + j]; M[p * r + j] = t;
                t = inv[c * r + j]; inv[c * r + j] = inv[p * r + j]; inv[p * r + j] = t;
            }
        double d = M[c * r + c];
        for (int j = 0; j < r; j++) { M[c * r + j] /= d; inv[c * r + j] /= d; }
        for (int i = 0; i < r; i++) {
            if (i == c) continue;
            double f = M[i * r + c];
            if (f == 0.0) continue;
            for (int j = 0; j < r; j++) {
                M[i * r + j] -= f * M[c * r + j];
                inv[i * r + j] -= f * inv[c * r + j];
            }
        }
    }
    return 0;
}

static double friction(const double *a, double v, double T) {
    double vt = v * T;
    return a[0] + a[1] * tanh(a[2] * v) + a[3] * T + a[4] * T * T + a[5] * T * T * T
        + a[6] * v + a[7] * vt + a[8] * vt * vt;
}

static double cooling_flow(const double *c, double slip, double t_mean) {
    double share = c[0] * pow(slip * RPM + 1.0, c[1]) + c[2] * pow(fmax(t_mean, 0.0), c[3])
        + c[4];
    double q = c[5] * share;
    return q < 0.0 ? 0.0 : (q > c[5] ? c[5] : q);
}

static double groove_flow(const double *g, double slip, double t_groove, double oil) {
    double rho = g[3] * (1.0 - g[4] * (oil - 40.0));
    double eta = g[5] * exp(-g[6] * (t_groove - 40.0));
    double vbar = 0.5 * g[1] * slip;
    return g[0] * g[0] / (12.0 * eta) * rho * vbar * vbar / g[1] * rho / g[2];
}

static void outputs(const Rom *m, const double *W, double torque, double *out) {
    const double *c = W + W_C(*m);
    double hot = c[0], mean = 0.0;
    for (int i = 0; i < m->nr; i++) {
        if (c[i] > hot) hot = c[i];
        mean += m->w[i] * c[i];
    }
    out[0] = torque;
    out[1] = W[W_READ(*m)];
    out[2] = hot;
    out[3] = mean;
}

/* the step matrices' inverses for a step of dt (BDF2's and the first step's) */
int rom_matrices(const double *P, double *W, double dt) {
    Rom m = rom_view(P);
    int r = m.r;
    double *tmp = W + W_TMP(m);
    for (int s = 0; s < 2; s++) {
        double coef = s == 0 ? 1.0 : 1.5;
        for (int i = 0; i < r; i++)
            for (int j = 0; j < r; j++)
                tmp[i * r + j] = (i == j) * coef / dt - m.A[i * r + j];
        if (invert(tmp, W + (s == 0 ? W_INV1(m) : W_INV2(m)), r)) return -1;
    }
    W[W_DT(m)] = dt;
    return 0;
}

/* the states at rest at the oil temperature; out: the outputs there */
int rom_setup(const double *P, double *W, double oil, double *out) {
    Rom m = rom_view(P);
    int r = m.r, nr = m.nr, k1 = m.k + 1;
    double *tmp = W + W_TMP(m), *z = W + W_Z(m);
    /* z = -A^-1 B[:, k] oil */
    memcpy(tmp, m.A, sizeof(double) * r * r);
    if (invert(tmp, W + W_INV1(m), r)) return -1;
    for (int i = 0; i < r; i++) {
        double s = 0.0;
        for (int j = 0; j < r; j++) s -= W[W_INV1(m) + i * r + j] * m.B[j * k1 + m.k] * oil;
        z[i] = s;
    }
    memcpy(W + W_ZP(m), z, sizeof(double) * r);
    for (int i = 0; i <= nr; i++) {
        double y = m.doil[i] * oil;
        for (int j = 0; j < r; j++) y += m.Cy[i * r + j] * z[j];
        if (i < nr) W[W_C(m) + i] = W[W_CP(m) + i] = y;
        else W[W_READ(m)] = y;
    }
    W[W_STEP(m)] = 0.0;
    W[W_DT(m)] = 0.0;
    W[W_OIL0(m)] = oil;
    outputs(&m, W, 0.0, out);
    return 0;
}

/* one step of dt with the inputs at its end; out: torque, reading, hottest and mean interface;
 * 0, or -1 if the step matrix is singular */
int rom_step(const double *P, double *W, double dt, double force, double slip, double oil,
             double *out) {
    Rom m = rom_view(P);
    int r = m.r, nr = m.nr, k = m.k, k1 = k + 1;
    if (W[W_DT(m)] != dt && rom_matrices(P, W, dt)) return -1;
    int first = W[W_STEP(m)] == 0.0;
    double *z = W + W_Z(m), *zp = W + W_ZP(m), *c = W + W_C(m), *cp = W + W_CP(m);
    double *Q = W + W_Q(m), *u = W + W_U(m), *rhs = W + W_RHS(m), *est = W + W_TMP(m);
    double p = force / P[I_AREA], torque = 0.0, t_mean = 0.0;
    for (int i = 0; i < nr; i++) {
        est[i] = first ? c[i] : 2.0 * c[i] - cp[i];
        double T = P[I_HOT] != 0.0 ? est[i] : W[W_OIL0(m)];   /* mu at the start otherwise */
        double mu = friction(P + I_MU, m.radius[i] * slip, T);
        Q[i] = mu * p * slip * m.radius[i] * m.area[i];
        torque += mu * m.radius[i] * m.area[i] * p;
        t_mean += m.w[i] * est[i];
    }
    for (int j = 0; j < k; j++) {
        double s = 0.0;
        for (int i = 0; i < nr; i++) s += m.project[j * nr + i] * Q[i];
        u[j] = s;
    }
    u[k] = oil;
    double dq = 0.0;
    if (P[I_FLOW] == 1.0) dq = cooling_flow(P + I_A12, slip, t_mean) - P[I_QREF];
    else if (P[I_FLOW] == 2.0) {
        double t_groove = 0.0;
        for (int j = 0; j < r; j++) t_groove += m.cg[j] * z[j];
        dq = groove_flow(P + I_GROOVE, slip, t_groove, oil) - P[I_QREF];
    }
    for (int i = 0; i < r; i++) {
        double s = first ? z[i] / dt : (2.0 * z[i] - 0.5 * zp[i]) / dt;
        for (int j = 0; j < k1; j++) s += (m.B[i * k1 + j] + dq * m.Nu[i * k1 + j]) * u[j];
        if (dq != 0.0)
            for (int j = 0; j < r; j++)
                s += dq * m.N[i * r + j] * (first ? z[j] : 2.0 * z[j] - zp[j]);
        rhs[i] = s;
    }
    const double *inv = W + (first ? W_INV1(m) : W_INV2(m));
    for (int i = 0; i < r; i++) zp[i] = z[i];
    for (int i = 0; i < r; i++) {
        double s = 0.0;
        for (int j = 0; j < r; j++) s += inv[i * r + j] * rhs[j];
        z[i] = s;
    }
    double tau = P[I_TAU], lag = tau > 0.0 ? 1.0 - exp(-dt / tau) : 1.0;
    for (int i = 0; i <= nr; i++) {
        double y = m.doil[i] * oil;
        for (int j = 0; j < r; j++) y += m.Cy[i * r + j] * z[j];
        for (int j = 0; j < nr; j++) y += m.Dy[i * nr + j] * Q[j];
        if (i < nr) { cp[i] = c[i]; c[i] = y; }
        else W[W_READ(m)] += lag * (y - W[W_READ(m)]);
    }
    W[W_STEP(m)] += 1.0;
    outputs(&m, W, torque * P[I_IFACES] * P[I_COPIES], out);
    return 0;
}

/* a whole run: n steps after the start; the outputs at every time (n + 1 rows of 4) */
int rom_run(const double *P, double *W, int n, double dt, const double *force, const double *slip,
            const double *oil, double *out) {
    if (rom_setup(P, W, oil[0], out)) return -1;
    for (int s = 1; s <= n; s++)
        if (rom_step(P, W, dt, force[s], slip[s], oil[s], out + 4 * s)) return -1;
    out[0] = out[4];   /* the torque is a rate: the first step's, as the full model's */
    return 0;
}
