/* The closed inner loop of hil/dynamics/kernel.py in C: IR pairs (eq. 4.1), summing
 * stage (eq. 4.2), FS-8 co-pilot and one RK4 step of the 6-DOF (eqs. 3.1-3.19) per
 * physics step, over several stretches of steps in one call.
 *
 * Written from the Python kernels (hil/sensors/ir.py roll_pitch_v, hil/actuation/
 * summing.py summing_stage_v, hil/actuation/copilot.py copilot_law, hil/dynamics/
 * integrate.py rk4_core, hil/dynamics/eom.py derivative_tuple) with the same IEEE double
 * operations in the same order and the same C math library calls, so that the results
 * are the Python kernel's bit for bit (tests/dynamics/test_native.py). That needs a
 * compiler that neither fuses nor reorders: hil/dynamics/native.py builds it with
 * -O2 -fno-fast-math -ffp-contract=off. Keep every expression's association as in the
 * Python source when editing either.
 *
 * Python raises ZeroDivisionError on a division by zero where C gives an infinity or a
 * NaN: every division here goes through quot(), which records a zero divisor, and the
 * call then returns 1, so that the Python kernel flies the call again and raises. The
 * math module's domain errors (sin of an infinity, say) give a NaN here, which the
 * caller sees in the results and treats the same way.
 */
#include <math.h>
#include <stdint.h>

/* Lengths of the input buffer's parts, in order: state, controls, wind, airframe
 * parameters (AircraftParams.packed), IR pairs (kernel.pack_ir), DAC outputs,
 * co-pilot parameters (CopilotParams.packed), co-pilot loop state, dt. */
enum { N_S = 12, N_C = 4, N_W = 3, N_K = 43, N_IR = 6, N_DAC = 4, N_CP = 14, N_LOOP = 4 };
/* Doubles per stretch in the output buffer: the state and the controls at its end. */
enum { PER_STRETCH = N_S + N_C };

static const int64_t LAYOUT[] = {N_S, N_C, N_W, N_K, N_IR, N_DAC, N_CP, N_LOOP, 1};

/* Rails of the IR pair outputs (hil/sensors/ir.py) and of the summing stage
 * (hil/actuation/summing.py), V. */
#define RAIL_LOW_V 0.0
#define RAIL_HIGH_V 3.3

/* The sizes above, so that the loader can refuse a library built for other tuples.
 * Writes at most n of them to sizes; returns how many there are. */
int64_t hil_kernel_layout(int64_t *sizes, int64_t n)
{
    int64_t count = (int64_t)(sizeof LAYOUT / sizeof LAYOUT[0]);
    for (int64_t i = 0; i < n && i < count; i++)
        sizes[i] = LAYOUT[i];
    return count;
}

static inline double quot(double a, double b, int *zero)
{
    if (b == 0.0)          /* -0.0 too, as Python */
        *zero = 1;
    return a / b;
}

static inline double clip_rails(double v)
{
    return v < RAIL_LOW_V ? RAIL_LOW_V : v > RAIL_HIGH_V ? RAIL_HIGH_V : v;
}

/* eom.derivative_tuple: the 12 time derivatives at state s. */
static void derivative(const double *s, const double *c, const double *w, const double *k,
                       double *out, int *zero)
{
    const double phi = s[3], theta = s[4], psi = s[5];
    const double u = s[6], v = s[7], ww = s[8], p = s[9], q = s[10], r = s[11];
    const double da = c[0], de = c[1], dr = c[2], thrust = c[3];
    const double wn = w[0], we = w[1], wd = w[2];
    const double mass = k[0], g = k[1], half_rho_s = k[2], span = k[3], chord = k[4],
                 k_induced = k[5], c1 = k[6], c2 = k[7], c3 = k[8], c4 = k[9], c5 = k[10],
                 c6 = k[11], c7 = k[12], c8 = k[13], c9 = k[14],
                 cl0 = k[15], cla = k[16], clde = k[17], clq = k[18],
                 cd0 = k[19], cl_min_drag = k[20], cdde = k[21], cdda = k[22], cddr = k[23],
                 cyb = k[24], cyda = k[25], cydr = k[26], cyp = k[27], cyr = k[28],
                 cm0 = k[29], cma = k[30], cmde = k[31], cmq = k[32],
                 clb = k[33], clda = k[34], cldr = k[35], clp = k[36], clr = k[37],
                 cnb = k[38], cnda = k[39], cndr = k[40], cnp = k[41], cnr = k[42];
    /* eom.re2b_tuple (eq. 2.7) */
    const double sph = sin(phi), cph = cos(phi), sth = sin(theta), cth = cos(theta);
    const double sps = sin(psi), cps = cos(psi);
    const double sphsth = sph * sth, cphsth = cph * sth;
    const double r11 = cth * cps, r12 = cth * sps, r13 = -sth;
    const double r21 = sphsth * cps - cph * sps, r22 = sphsth * sps + cph * cps, r23 = sph * cth;
    const double r31 = cphsth * cps + sph * sps, r32 = cphsth * sps - sph * cps, r33 = cph * cth;
    /* Air-relative velocity, airspeed and aerodynamic angles (eqs. 3.17-3.19). */
    const double ur = u - (r11 * wn + r12 * we + r13 * wd);
    const double vr = v - (r21 * wn + r22 * we + r23 * wd);
    const double wr = ww - (r31 * wn + r32 * we + r33 * wd);
    const double uw = sqrt(ur * ur + wr * wr);
    const double vt = sqrt(uw * uw + vr * vr);
    const double alpha = atan2(wr, ur);
    const double sb = quot(vr, vt, zero);
    const double beta = asin(sb);
    const double cb = quot(uw, vt, zero);
    double ca, sa;
    if (uw > 0.0) {
        ca = quot(ur, uw, zero);
        sa = quot(wr, uw, zero);
    } else {
        ca = 1.0;
        sa = 0.0;
    }
    /* Coefficient build-up, eqs. 3.9-3.11 and 3.14-3.16. */
    const double qbar_s = half_rho_s * vt * vt;
    const double hb = quot(0.5 * span, vt, zero);
    const double hc = quot(0.5 * chord, vt, zero);
    const double c_lift = cl0 + cla * alpha + clde * de + hc * clq * q;
    const double dcl = c_lift - cl_min_drag;
    const double c_drag = cd0 + dcl * dcl * k_induced + cdde * de + cdda * da + cddr * dr;
    const double c_side = cyb * beta + cydr * dr + cyda * da + hb * (cyp * p + cyr * r);
    const double c_roll = clb * beta + clda * da + cldr * dr + hb * (clp * p + clr * r);
    const double c_pitch = cm0 + cma * alpha + cmde * de + hc * cmq * q;
    const double c_yaw = cnb * beta + cnda * da + cndr * dr + hb * (cnp * p + cnr * r);
    const double drag = qbar_s * c_drag;
    const double side = qbar_s * c_side;
    const double lift = qbar_s * c_lift;
    const double lw = qbar_s * span * c_roll;
    const double mw = qbar_s * chord * c_pitch;
    const double nw = qbar_s * span * c_yaw;
    /* Wind axes -> body (eqs. 3.8, 3.13). */
    const double cacb = ca * cb, casb = ca * sb, sacb = sa * cb, sasb = sa * sb;
    const double fx = -drag * cacb - side * casb + lift * sa;
    const double fy = -drag * sb + side * cb;
    const double fz = -drag * sacb - side * sasb - lift * ca;
    const double l_b = cacb * lw - casb * mw - sa * nw;
    const double m_b = sb * lw + cb * mw;
    const double n_b = sacb * lw - sasb * mw + ca * nw;
    /* Eq. 3.4 */
    const double inv_m = quot(1.0, mass, zero);
    out[6] = (fx + thrust) * inv_m + r13 * g + r * v - q * ww;
    out[7] = fy * inv_m + r23 * g + p * ww - r * u;
    out[8] = fz * inv_m + r33 * g + q * u - p * v;
    /* Eq. 3.3 */
    out[9] = (c1 * r + c2 * p) * q + c3 * l_b + c4 * n_b;
    out[10] = c5 * p * r - c6 * (p * p - r * r) + c7 * m_b;
    out[11] = (c8 * p - c2 * r) * q + c4 * l_b + c9 * n_b;
    /* Eq. 3.2 */
    const double inv_cth2 = quot(1.0, r23 * r23 + r33 * r33, zero);
    const double qs_rc_cth = q * r23 + r * r33;
    out[3] = p - r13 * qs_rc_cth * inv_cth2;
    out[4] = (q * r33 - r * r23) * sqrt(inv_cth2);
    out[5] = qs_rc_cth * inv_cth2;
    /* Eq. 3.1 */
    out[0] = r11 * u + r21 * v + r31 * ww;
    out[1] = r12 * u + r22 * v + r32 * ww;
    out[2] = r13 * u + r23 * v + r33 * ww;
}

/* integrate.rk4_core for one step: s is advanced in place. */
static void rk4_step(double *s, const double *c, const double *w, double dt, const double *k,
                     int *zero)
{
    const double h2 = 0.5 * dt;
    const double h6 = dt / 6.0;
    double k1[N_S], k2[N_S], k3[N_S], k4[N_S], x[N_S];
    derivative(s, c, w, k, k1, zero);
    for (int i = 0; i < N_S; i++)
        x[i] = s[i] + h2 * k1[i];
    derivative(x, c, w, k, k2, zero);
    for (int i = 0; i < N_S; i++)
        x[i] = s[i] + h2 * k2[i];
    derivative(x, c, w, k, k3, zero);
    for (int i = 0; i < N_S; i++)
        x[i] = s[i] + dt * k3[i];
    derivative(x, c, w, k, k4, zero);
    for (int i = 0; i < N_S; i++)
        s[i] = s[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

/* copilot._sensed_angle */
static double sensed_angle(double v_fs8, double voffset_v, double gain_v, int *zero)
{
    const double x = quot(voffset_v - v_fs8, gain_v, zero);
    return asin(x < -1.0 ? -1.0 : x > 1.0 ? 1.0 : x);
}

static double clip_limit(double x, double limit)
{
    return x < -limit ? -limit : x > limit ? limit : x;
}

/* kernel.inner_steps: n closed-loop steps; s, c and loop advanced in place. */
static void inner_steps(double *s, double *c, const double *w, const double *k,
                        const double *ir, const double *dac, const double *cp, double *loop,
                        double dt, int64_t n, int *zero)
{
    const double roll_vmax = ir[0], roll_voffset = ir[1], roll_bias = ir[2];
    const double pitch_vmax = ir[3], pitch_voffset = ir[4], pitch_bias = ir[5];
    const double pitch_plus = dac[0], bank_plus = dac[1], pitch_minus = dac[2],
                 bank_minus = dac[3];
    const double voffset_v = cp[0], vmax_v = cp[1], roll_kp = cp[2], roll_ki = cp[3],
                 roll_kd = cp[4], pitch_kp = cp[5], pitch_ki = cp[6], pitch_kd = cp[7],
                 aileron_limit = cp[8], elevator_limit = cp[9], aileron_trim = cp[10],
                 elevator_trim = cp[11], roll_demand = cp[12], pitch_demand = cp[13];
    for (int64_t i = 0; i < n; i++) {
        const double phi = s[3], theta = s[4], p = s[9], q = s[10], r = s[11];
        /* ir.roll_pitch_v (eq. 4.1) */
        const double roll_ir = clip_rails(roll_voffset - (roll_vmax - roll_voffset)
                                          * (sin(phi) * cos(theta)));
        const double pitch_ir = clip_rails(pitch_voffset - (pitch_vmax - pitch_voffset)
                                           * sin(theta));
        /* summing.summing_stage_v (eq. 4.2) */
        const double v_roll = clip_rails(roll_ir + roll_bias + bank_plus - bank_minus);
        const double v_pitch = clip_rails(pitch_ir + pitch_bias + pitch_plus - pitch_minus);
        /* copilot.copilot_law */
        const double roll_int = loop[0], pitch_int = loop[1];
        const double gain_v = vmax_v - voffset_v;
        const double e_roll = sensed_angle(v_roll, voffset_v, gain_v, zero) - roll_demand;
        const double e_pitch = sensed_angle(v_pitch, voffset_v, gain_v, zero) - pitch_demand;
        const double sph = sin(phi), cph = cos(phi);
        const double phidot = p + tan(theta) * (sph * q + cph * r);
        const double thetadot = cph * q - sph * r;
        const double aileron = aileron_trim + roll_kp * e_roll + roll_ki * roll_int
                               + roll_kd * phidot;
        const double elevator = elevator_trim + pitch_kp * e_pitch + pitch_ki * pitch_int
                                + pitch_kd * thetadot;
        loop[0] = roll_int + e_roll * dt;
        loop[1] = pitch_int + e_pitch * dt;
        loop[2] = e_roll;
        loop[3] = e_pitch;
        c[0] = clip_limit(aileron, aileron_limit);
        c[1] = clip_limit(elevator, elevator_limit);
        rk4_step(s, c, w, dt, k, zero);
    }
}

/* kernel.inner_segments over flat buffers.
 *
 * in:  state, controls, wind, airframe, IR, DAC, co-pilot, loop state and dt, in the
 *      order and lengths of LAYOUT (91 doubles)
 * counts: n_counts step counts, one per stretch
 * out: per stretch the state (12) and controls (4) at its end, then the loop state (4):
 *      n_counts * 16 + 4 doubles
 * Returns 0, or 1 if a divisor was zero somewhere (Python would have raised
 * ZeroDivisionError; the values in out are then meaningless). */
int hil_inner_segments(const double *in, const int64_t *counts, int64_t n_counts, double *out)
{
    double s[N_S], c[N_C], loop[N_LOOP];
    const double *w = in + N_S + N_C;
    const double *k = w + N_W;
    const double *ir = k + N_K;
    const double *dac = ir + N_IR;
    const double *cp = dac + N_DAC;
    const double dt = cp[N_CP + N_LOOP];
    int zero = 0;
    for (int i = 0; i < N_S; i++)
        s[i] = in[i];
    for (int i = 0; i < N_C; i++)
        c[i] = in[N_S + i];
    for (int i = 0; i < N_LOOP; i++)
        loop[i] = cp[N_CP + i];
    for (int64_t j = 0; j < n_counts; j++) {
        inner_steps(s, c, w, k, ir, dac, cp, loop, dt, counts[j], &zero);
        for (int i = 0; i < N_S; i++)
            out[j * PER_STRETCH + i] = s[i];
        for (int i = 0; i < N_C; i++)
            out[j * PER_STRETCH + N_S + i] = c[i];
    }
    for (int i = 0; i < N_LOOP; i++)
        out[n_counts * PER_STRETCH + i] = loop[i];
    return zero;
}
