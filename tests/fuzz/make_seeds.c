/* Writes the seed corpora of the fuzz targets (run once; the outputs are in the repository). */
#include <stdio.h>
#include <string.h>

#include "io/link.h"
#include "rrr_command_t.h"

static void put(const char *path, const uint8_t *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (f) {
        fwrite(p, 1, n, f);
        fclose(f);
    }
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : ".";
    char path[512];
    uint8_t pay[LINK_MAX_PAYLOAD], wire[LINK_MAX_WIRE * 3];
    size_t n;
    link_joints_t j = {7, {100, -200, 300}, {40, -60, 290}, {1u, 2u, 1u}, 1u};
    n = link_pack(LINK_JOINTS, 1, pay, link_put_joints(&j, pay), wire, sizeof wire);
    snprintf(path, sizeof path, "%s/link/joints.bin", dir), put(path, wire, n);
    link_voltages_t v = {7, {1.5, -2.0, 0.25}, 1};
    n = link_pack(LINK_VOLTAGES, 2, pay, link_put_voltages(&v, pay), wire, sizeof wire);
    snprintf(path, sizeof path, "%s/link/voltages.bin", dir), put(path, wire, n);
    rrr_telemetry_frame_t f;
    memset(&f, 0, sizeof f);
    f.seq = 3;
    n = link_pack(LINK_TELEMETRY, 3, pay, link_put_telemetry(&f, pay), wire, sizeof wire);
    snprintf(path, sizeof path, "%s/link/telemetry.bin", dir), put(path, wire, n);
    rrr_cmd_t c;
    memset(&c, 0, sizeof c);
    c.type = RRR_CMD_SETPOINT;
    c.pose[0] = RR(0.40), c.pose[1] = RR(0.45), c.move_time = RR(1.0);
    size_t pl = link_put_command(&c, pay);
    n = link_pack(LINK_COMMAND, 4, pay, pl, wire, sizeof wire);
    snprintf(path, sizeof path, "%s/link/command.bin", dir), put(path, wire, n);
    snprintf(path, sizeof path, "%s/command/link_setpoint.bin", dir), put(path, pay, pl);
    c.type = RRR_CMD_GAINS;
    c.law = 1;
    for (int i = 0; i < 3; i++)
        c.pid.Kp[i] = RR(2850.0), c.pid.Ki[i] = RR(100.0), c.pid.Kd[i] = RR(250.0);
    pl = link_put_command(&c, pay);
    snprintf(path, sizeof path, "%s/command/link_gains.bin", dir), put(path, pay, pl);
    rrr_command_t m;
    memset(&m, 0, sizeof m);
    m.type = 5;
    m.pose[0] = 0.40, m.pose[1] = 0.45, m.move_time = 1.0;
    m.scenario = "";
    uint8_t buf[1024];
    int len = rrr_command_t_encode(buf, 0, sizeof buf, &m);
    snprintf(path, sizeof path, "%s/command/lcm_setpoint.bin", dir), put(path, buf, (size_t)len);
    m.type = 7;
    m.circle[0] = 0.3, m.circle[1] = 0.4, m.circle[2] = 0.12, m.circle[3] = 1.57;
    len = rrr_command_t_encode(buf, 0, sizeof buf, &m);
    snprintf(path, sizeof path, "%s/command/lcm_circle.bin", dir), put(path, buf, (size_t)len);
    return 0;
}
