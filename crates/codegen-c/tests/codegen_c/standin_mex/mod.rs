//! A stand-in `mex.h` for compiling the generated MEX gateways without MATLAB: the few C Matrix
//! API functions they use. (The CLI tests also build them with Octave's real `mex.h`.)

/// The header's text.
pub const MEX_H: &str = r#"
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
typedef struct { size_t m, n; double *pr; } mxArray;
typedef enum { mxREAL, mxCOMPLEX } mxComplexity;
static inline double *mxGetPr(const mxArray *a) { return a->pr; }
static inline size_t mxGetNumberOfElements(const mxArray *a) { return a->m * a->n; }
static inline int mxIsDouble(const mxArray *a) { (void)a; return 1; }
static inline int mxIsComplex(const mxArray *a) { (void)a; return 0; }
static inline mxArray *mxCreateDoubleMatrix(size_t m, size_t n, mxComplexity c)
{
    mxArray *a = (mxArray *)malloc(sizeof(mxArray));
    (void)c;
    a->m = m; a->n = n; a->pr = (double *)calloc(m * n + 1, sizeof(double));
    return a;
}
static inline void mexErrMsgIdAndTxt(const char *id, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", id);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    exit(1);
}
"#;
