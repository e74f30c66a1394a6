/* Times the generated C functions of one chain size at the test state.
 *
 * Compiled once per N with -DNQ=N, and -DSYMPY_FN=sympy_chainN (and -DSYMPY_SE_FN=sympy_symengine_chainN) when
 * sympy produced them, -DCASADI_FN=casadi_chainN for CasADi. The generated sources are separate translation
 * units (no LTO), so the calls cannot be inlined or elided; the outputs are also summed into a volatile sink.
 *
 * Usage: driver REPEATS    Prints one JSON object with ns per call (median of REPEATS loops of about 0.2 s
 * each, and as "fastest" the fastest of 2,000 short batches of about 20 us, which other jobs on a shared machine
 * can stretch but never shrink) and the outputs at the test state.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#ifndef NQ
#error "compile with -DNQ=N"
#endif

static volatile double sink;

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n) {
    double s[64];
    int i;
    for (i = 0; i < n; i++) s[i] = v[i];
    qsort(s, (size_t)n, sizeof(double), cmp);
    return n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
}

static void print_timing(const char *name, const double *ns, int repeats, long iters, double fastest) {
    int r;
    printf("\"%s\": {\"iters\": %ld, \"ns\": %.6g, \"fastest\": %.6g, \"ns_all\": [", name, iters,
           median((double *)ns, repeats), fastest);
    for (r = 0; r < repeats; r++) printf("%s%.6g", r ? ", " : "", ns[r]);
    printf("]");
}

/* M is printed row by row; col_major says how it is stored. */
static void print_outputs(const char *mname, const double *M, int col_major, const char *vname, const double *v) {
    int r, c;
    printf(", \"%s\": [", mname);
    for (r = 0; r < NQ; r++) {
        printf("%s[", r ? ", " : "");
        for (c = 0; c < NQ; c++) printf("%s%.17g", c ? ", " : "", col_major ? M[r + c * NQ] : M[r * NQ + c]);
        printf("]");
    }
    printf("], \"%s\": [", vname);
    for (r = 0; r < NQ; r++) printf("%s%.17g", r ? ", " : "", v[r]);
    printf("]}");
}

/* Calibrate a loop of CALL to about 0.2 s, then time REPEATS loops into ns[], then 2,000 batches of a
 * ten-thousandth of the loop (about 20 us) into fastest_out, the fastest of them. */
#define TIME_LOOP(CALL, ACC, ns, repeats, iters_out, fastest_out)                     \
    do {                                                                              \
        long iters_ = 64, k_;                                                         \
        int r_;                                                                       \
        double acc_ = 0.0, t0_, s_;                                                   \
        for (;;) {                                                                    \
            t0_ = now();                                                              \
            for (k_ = 0; k_ < iters_; k_++) { CALL; acc_ += (ACC); }                  \
            s_ = now() - t0_;                                                         \
            if (s_ > 0.05) break;                                                     \
            iters_ *= 2;                                                              \
        }                                                                             \
        iters_ = (long)(iters_ * 0.2 / s_);                                           \
        if (iters_ < 1) iters_ = 1;                                                   \
        for (r_ = 0; r_ < (repeats); r_++) {                                          \
            t0_ = now();                                                              \
            for (k_ = 0; k_ < iters_; k_++) { CALL; acc_ += (ACC); }                  \
            (ns)[r_] = (now() - t0_) * 1e9 / (double)iters_;                          \
        }                                                                             \
        {                                                                             \
            long count_ = iters_ / 10000 > 0 ? iters_ / 10000 : 1;                    \
            double best_ = 1e300, b_;                                                 \
            for (r_ = 0; r_ < 2000; r_++) {                                           \
                t0_ = now();                                                          \
                for (k_ = 0; k_ < count_; k_++) { CALL; acc_ += (ACC); }              \
                b_ = (now() - t0_) * 1e9 / (double)count_;                            \
                if (b_ < best_) best_ = b_;                                           \
            }                                                                         \
            (fastest_out) = best_;                                                    \
        }                                                                             \
        sink = acc_;                                                                  \
        (iters_out) = iters_;                                                         \
    } while (0)

#ifdef SYMPY_FN
void SYMPY_FN(const double *q, const double *qd, double *M, double *forcing);
#endif
#ifdef SYMPY_SE_FN
void SYMPY_SE_FN(const double *q, const double *qd, double *M, double *forcing);
#endif
#ifdef CASADI_FN
#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
/* casadi_int is long long int in CasADi's generated code unless redefined. */
int CASADI_FN(const double **arg, double **res, long long int *iw, double *w, int mem);
int CAT(CASADI_FN, _work)(long long int *sz_arg, long long int *sz_res, long long int *sz_iw, long long int *sz_w);
#endif

int main(int argc, char **argv) {
    int repeats = argc > 1 ? atoi(argv[1]) : 5;
    double q[NQ], qd[NQ], M[NQ * NQ], v[NQ], ns[64], fastest = 0.0;
    long iters;
    int i;
    if (repeats < 1 || repeats > 64) {
        fprintf(stderr, "REPEATS must be in 1..64\n");
        return 2;
    }
    for (i = 1; i <= NQ; i++) {
        q[i - 1] = sin(0.7 * i + 0.3);
        qd[i - 1] = cos(1.1 * i);
    }
    (void)M; (void)v; (void)ns; (void)iters; (void)fastest;
    printf("{\"n\": %d", NQ);
#ifdef SYMPY_FN
    TIME_LOOP(SYMPY_FN(q, qd, M, v), M[NQ - 1] + v[NQ - 1], ns, repeats, iters, fastest);
    printf(",\n");
    print_timing("sympy", ns, repeats, iters, fastest);
    SYMPY_FN(q, qd, M, v);
    print_outputs("M", M, 0, "forcing", v);
#endif
#ifdef SYMPY_SE_FN
    TIME_LOOP(SYMPY_SE_FN(q, qd, M, v), M[NQ - 1] + v[NQ - 1], ns, repeats, iters, fastest);
    printf(",\n");
    print_timing("sympy_symengine", ns, repeats, iters, fastest);
    SYMPY_SE_FN(q, qd, M, v);
    print_outputs("M", M, 0, "forcing", v);
#endif
#ifdef CASADI_FN
    {
        long long int sz_arg, sz_res, sz_iw, sz_w;
        const double **arg;
        double **res, *w;
        long long int *iw;
        CAT(CASADI_FN, _work)(&sz_arg, &sz_res, &sz_iw, &sz_w);
        arg = calloc((size_t)(sz_arg > 2 ? sz_arg : 2), sizeof *arg);
        res = calloc((size_t)(sz_res > 2 ? sz_res : 2), sizeof *res);
        iw = calloc((size_t)(sz_iw > 1 ? sz_iw : 1), sizeof *iw);
        w = calloc((size_t)(sz_w > 1 ? sz_w : 1), sizeof *w);
        if (!arg || !res || !iw || !w) {
            fprintf(stderr, "out of memory\n");
            return 1;
        }
        arg[0] = q; arg[1] = qd;
        res[0] = M; res[1] = v;
        TIME_LOOP(CASADI_FN(arg, res, iw, w, 0), M[NQ - 1] + v[NQ - 1], ns, repeats, iters, fastest);
        printf(",\n");
        print_timing("casadi", ns, repeats, iters, fastest);
        CASADI_FN(arg, res, iw, w, 0);
        print_outputs("M", M, 1, "nle", v);
        free(arg); free(res); free(iw); free(w);
    }
#endif
    printf("}\n");
    return 0;
}
