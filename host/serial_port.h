/* serial_port.h - host byte streams for the bench: a pty pair, a tty, or a TCP
 * connection to 127.0.0.1 (QEMU's chardev), as a link_port_t. */
#ifndef RRR_SERIAL_PORT_H
#define RRR_SERIAL_PORT_H

#include <stddef.h>

#include "io/hal_link.h"

/* A new pty: returns the master fd and writes the slave's path into path. -1 on error. */
int serial_open_pty(char *path, size_t len);
/* A tty (the pty's slave, or a real serial device) in raw mode. -1 on error. */
int serial_open_tty(const char *path);
/* A TCP connection to 127.0.0.1:port (only the loopback is allowed), retried for up to
 * wait_ms. -1 on error. */
int serial_connect_local(int port, int wait_ms);
/* The link_port_t over fd (non-blocking reads, writes that finish or fail). */
link_port_t serial_port(int *fd);

#endif
