/* float.h for the native board: double is IEEE binary32, as float. */
#ifndef __HIL_FLOAT_H
#define __HIL_FLOAT_H
#define FLT_RADIX 2
#define FLT_MANT_DIG 24
#define FLT_DIG 6
#define FLT_EPSILON 1.19209290e-07F
#define FLT_MIN 1.17549435e-38F
#define FLT_MAX 3.40282347e+38F
#define FLT_MIN_EXP (-125)
#define FLT_MAX_EXP 128
#define DBL_MANT_DIG FLT_MANT_DIG
#define DBL_DIG FLT_DIG
#define DBL_EPSILON FLT_EPSILON
#define DBL_MIN FLT_MIN
#define DBL_MAX FLT_MAX
#define DBL_MIN_EXP FLT_MIN_EXP
#define DBL_MAX_EXP FLT_MAX_EXP
#define LDBL_MANT_DIG FLT_MANT_DIG
#define LDBL_EPSILON FLT_EPSILON
#define LDBL_MIN FLT_MIN
#define LDBL_MAX FLT_MAX
#define FLT_EVAL_METHOD 0
#endif
