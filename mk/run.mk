# mk/run.mk - the programs at work: benchmarks, the paper's scenarios, live monitoring, lcm-spy.
# (included by the top-level Makefile, which sets BUILD, the flags and the source lists)

# --- benchmarks: measured side by side, never asserted ------------------------
bench:
	$(ENSURE) bench
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory apps cross cross-m3
	$(Q)$(MAKE) --no-print-directory REAL=float $(call variant,float)/rrr-bench
	$(Q)$(MAKE) --no-print-directory REAL=fixed $(call variant,fixed)/rrr-bench
	$(Q)$(VPY) tools/bench/bench.py $(BUILD)

# --- the paper's scenarios ---------------------------------------------------
run:
	$(ENSURE) run
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory apps
	$(Q)sh tools/run_scenarios.sh $(BUILD) $(VPY)

# --- the laws on plants that differ from the model (the README's robustness table) ---
robustness:
	$(ENSURE) run
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory $(BUILD)/rrr-sim
	$(Q)$(VPY) -m rrr_tools.robustness --sim $(BUILD)/rrr-sim --robot robots/paper.yaml -o $(BUILD)/robustness.md

# --- live monitoring (a user's machine: LCM's default udpm URL) ---------------
# Here, with no network of its own, run it only inside a private network namespace:
#   unshare -n sh -c 'ip link set lo up; ip route add 224.0.0.0/4 dev lo; make live'
# LIVE_DURATION=0 runs until Ctrl-C (SIGINT: the summary, then the exit); LIVE_OPTS adds any rrr-sim
# option (--summary-json FILE, --auth-key FILE, --rt-priority N --cpu 1, --xd ..., --kp ...).
# A stall of the host stops the simulated robot's time: a busy machine faults nothing.
LIVE_SCENARIO ?= pid
LIVE_DURATION ?= 60
LIVE_OPTS ?=
live:
	$(ENSURE) live
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory apps
	@echo "rrr-sim --scenario $(LIVE_SCENARIO) paced in real time on LCM's default URL; watch with"
	@echo "  .venv/bin/rrr-monitor --text    or    make spy"
	$(Q)$(BUILD)/rrr-sim --scenario $(LIVE_SCENARIO) --duration $(LIVE_DURATION) --realtime --lcm default $(LIVE_OPTS)

types-jar: $(TYPES_JAR)

# lcm-spy with the project's types on its class path, so every channel decodes by name.
# (Debian's /usr/bin/lcm-spy script passes -Xincgc, which Java 17 refuses.)
SPY_URL ?= $(or $(LCM_DEFAULT_URL),udpm://239.255.76.67:7667?ttl=0)
spy:
	$(ENSURE) spy
	$(Q)$(MAKE) --no-print-directory $(TYPES_JAR)
	CLASSPATH=$(abspath $(TYPES_JAR)) java -cp /usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$(abspath $(TYPES_JAR)) \
	  lcm.spy.Spy --lcm-url='$(SPY_URL)'

