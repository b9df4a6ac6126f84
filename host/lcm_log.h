/* lcm_log.h - reading an LCM log file whole, or not at all: a truncated or corrupt log is found
 * (LCM's reader stops at the first bad event; the bytes after it are the evidence) and named
 * with its offset and how many events were read; special files are refused (a device would
 * never end). */
#ifndef RRR_LCM_LOG_H
#define RRR_LCM_LOG_H

#include <lcm/eventlog.h>

/* Each event to cb (which returns 0 to go on, non-zero to stop with that code). 0 when the
 * whole file was read; 2 after a message "<opt> <path>: ..." otherwise. *events: how many. */
typedef int (*lcm_log_cb)(void *user, const lcm_eventlog_event_t *ev);
int lcm_log_read(const char *opt, const char *path, lcm_log_cb cb, void *user, long *events);

/* The file of a file:// LCM URL (without its ?options) into buf; 0, or -1 when not file://. */
int lcm_log_url_path(const char *url, char *buf, size_t len);

/* For a file:// URL: a temporary file beside its log (created, so the name is ours) and the
 * same URL naming it, for a run to write to and rename into place once the log is verified.
 * 0; 1 when the URL is not a file:// URL written with mode=w (nothing to do); 2 after a message. */
int lcm_log_tmp_url(const char *url, char *tmp_url, size_t url_len, char *tmp_path, size_t path_len);

#endif
