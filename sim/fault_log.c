/* fault_log.c - the faults a run latched, first and last, as a host program sees them (fault_log.h). */
#include "fault_log.h"

#include <math.h>
#include <string.h>

void fault_log_init(fault_log_t *l)
{
    memset(l, 0, sizeof *l);
    l->seen = RRR_OK;
}

int fault_log_see(fault_log_t *l, rrr_err_t kind, uint32_t tick, double t, double value)
{
    if (kind == RRR_OK) {
        l->seen = RRR_OK;
        return 0;
    }
    if (kind == l->seen && tick == l->seen_tick && (value == l->seen_value || (isnan(value) && isnan(l->seen_value))))
        return 0;
    l->seen = kind, l->seen_tick = tick, l->seen_value = value;
    const fault_event_t e = {kind, t, value};
    if (l->latched++ == 0)
        l->first = e;
    l->last = e;
    return 1;
}

void fault_log_forget(fault_log_t *l) { l->seen = RRR_OK; }

void fault_log_text(const fault_log_t *l, rrr_err_t at_end, char *buf, size_t len)
{
    if (l->latched == 0) {
        snprintf(buf, len, "none");
        return;
    }
    int n =
        snprintf(buf, len, "%s at t = %.3f s (value %.6g)", rrr_strerror(l->first.kind), l->first.t, l->first.value);
    if (l->latched > 1 && n >= 0 && (size_t)n < len)
        n += snprintf(buf + n, len - (size_t)n, "; %u latched in the run, the last: %s at t = %.3f s (value %.6g)",
                      l->latched, rrr_strerror(l->last.kind), l->last.t, l->last.value);
    if (at_end == RRR_OK && n >= 0 && (size_t)n < len)
        snprintf(buf + n, len - (size_t)n, "; none latched at the end (cleared)");
}

static void json_str(FILE *f, const char *key, rrr_err_t e)
{
    fprintf(f, "  \"%s\": \"%s\",\n", key, e == RRR_OK ? "ok" : rrr_strerror(e));
}

static void json_num(FILE *f, const char *key, int valid, double v)
{
    if (valid && isfinite(v))
        fprintf(f, "  \"%s\": %.10g,\n", key, v);
    else
        fprintf(f, "  \"%s\": null,\n", key);
}

void fault_log_json(FILE *f, const fault_log_t *l, rrr_err_t at_end)
{
    const int any = l->latched > 0;
    json_str(f, "fault", any ? l->first.kind : RRR_OK);
    fprintf(f, "  \"fault_code\": %d,\n", any ? (int)l->first.kind : 0);
    json_num(f, "fault_time_s", any, l->first.t);
    json_num(f, "fault_value", any, l->first.value);
    fprintf(f, "  \"faults_latched\": %u,\n", l->latched);
    json_str(f, "last_fault", any ? l->last.kind : RRR_OK);
    fprintf(f, "  \"last_fault_code\": %d,\n", any ? (int)l->last.kind : 0);
    json_num(f, "last_fault_time_s", any, l->last.t);
    json_num(f, "last_fault_value", any, l->last.value);
    json_str(f, "fault_at_end", at_end);
}
