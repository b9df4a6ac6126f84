/* rt.c - a paced loop as a Linux real-time process: priority, affinity, locked memory (rt.h). */
#define _GNU_SOURCE /* sched_setaffinity, CPU_SET */
#include "rt.h"

#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

/* the stack the loop may use, touched once so that no page fault happens in the loop */
#define PREFAULT_STACK (256 * 1024)

static void prefault_stack(void)
{
    volatile unsigned char buf[PREFAULT_STACK];
    for (size_t i = 0; i < sizeof buf; i += 4096)
        buf[i] = 0;
}

int rt_apply(const rt_opts_t *o, char *err, size_t errlen)
{
    if (o->cpu >= 0) {
        const long n = sysconf(_SC_NPROCESSORS_CONF);
        if (o->cpu >= CPU_SETSIZE || (n > 0 && o->cpu >= n)) {
            snprintf(err, errlen, "--cpu %d: this machine has CPUs 0..%ld", o->cpu, n - 1);
            return -1;
        }
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(o->cpu, &set);
        if (sched_setaffinity(0, sizeof set, &set) != 0) {
            snprintf(err, errlen, "--cpu %d: %s", o->cpu, strerror(errno));
            return -1;
        }
    }
    if (o->lock) {
        if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
            snprintf(err, errlen, "locking memory (mlockall): %s (needs root, CAP_IPC_LOCK or a memlock limit)",
                     strerror(errno));
            return -1;
        }
        prefault_stack();
    }
    if (o->priority > 0) {
        const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
        if (o->priority < lo || o->priority > hi) {
            snprintf(err, errlen, "--rt-priority %d: SCHED_FIFO priorities are %d..%d", o->priority, lo, hi);
            return -1;
        }
        struct sched_param sp = {.sched_priority = o->priority};
        const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
        if (e != 0) {
            snprintf(err, errlen,
                     "--rt-priority %d: SCHED_FIFO %s (needs root, CAP_SYS_NICE or an rtprio limit in "
                     "/etc/security/limits.conf)",
                     o->priority, e == EPERM ? "not permitted" : strerror(e));
            return -1;
        }
    }
    return 0;
}

int rt_helper_priority(void)
{
    int policy;
    struct sched_param sp;
    if (pthread_getschedparam(pthread_self(), &policy, &sp) != 0)
        return 0;
    if ((policy == SCHED_FIFO || policy == SCHED_RR) && sp.sched_priority > 1)
        return sp.sched_priority - 1;
    return 0;
}
