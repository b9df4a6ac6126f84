/*
 * rt.h - the host side of a paced loop as a real-time process (Linux): SCHED_FIFO priority,
 * CPU affinity, locked and prefaulted memory. Host programs only (rrr-sim --realtime,
 * rrr-hil-plant); the firmware never sees it.
 */
#ifndef RRR_HOST_RT_H
#define RRR_HOST_RT_H

#include <stddef.h>

typedef struct {
    int priority; /* SCHED_FIFO priority 1..99 of the calling thread; 0: the default scheduler */
    int cpu;      /* the CPU to run on; -1: any */
    int lock;     /* 1: mlockall(current and future) and prefault the stack */
} rt_opts_t;

/* Apply opts to the calling thread (and the process's memory). 0, or -1 with the reason in err
 * (not permitted, no such CPU, no memory to lock): nothing is half applied that matters, the
 * caller reports and exits. */
int rt_apply(const rt_opts_t *opts, char *err, size_t errlen);

/* The SCHED_FIFO priority a helper thread (the LCM I/O thread) should take so that it runs
 * below the calling thread: its priority - 1 when that is FIFO/RR above 1, else 0 (the
 * default scheduler). */
int rt_helper_priority(void);

#endif
