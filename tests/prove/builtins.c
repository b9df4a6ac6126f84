/* builtins.c - what Eva needs to know of the GCC builtins the fixed-point code calls: their
 * contracts, as GCC documents them. Read by Frama-C only (make prove), never compiled. */

/* the number of leading zero bits of x; undefined for 0 (the callers test for 0 first) */
/*@ requires x != 0;
    assigns \result \from x;
    ensures 0 <= \result <= 63; */
int __builtin_clzll(unsigned long long x);
