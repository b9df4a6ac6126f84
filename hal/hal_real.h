/*
 * hal_real.h - the number type the HAL contract speaks in (the control path's real_t).
 *
 * Chosen at build time, once for the whole image: double (default), float
 * (RRR_REAL_FLOAT) or int32 Q12.19 fixed point (RRR_REAL_FIXED: value = raw / 2^19, range
 * +-4096, step 1.9e-6; firmware/num/FIXED_POINT.md). A HAL converts its readings into this
 * type and its outputs from it; the arithmetic on it lives with the core (firmware/num/real.h),
 * so the contract depends on nothing of the core it serves.
 */
#ifndef RRR_HAL_REAL_H
#define RRR_HAL_REAL_H

#include <stdint.h>

#if defined(RRR_REAL_FIXED)
typedef int32_t real_t;
#define RR_TYPE_NAME "fixed"
#elif defined(RRR_REAL_FLOAT)
typedef float real_t;
#define RR_TYPE_NAME "float"
#else
typedef double real_t;
#define RR_TYPE_NAME "double"
#endif

#endif
