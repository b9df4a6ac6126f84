/* sim_replay.h - feed a recorded run's joint readings back through the firmware. */
#ifndef RRR_SIM_REPLAY_H
#define RRR_SIM_REPLAY_H

/* Replays LOG (lcm-logger format, with RRR_RUN_INFO and every tick's RRR_TELEMETRY):
 * rebuilds the run's configuration from its recorded arguments, feeds each tick's HAL
 * reading to the runtime (no plant), and compares the voltages, the estimate, the mode
 * and the fault with the recorded ones. Returns the exit code: 0 identical, 1 different,
 * 2 the log cannot be replayed (message on stderr). */
int sim_replay(const char *log_path);

#endif
