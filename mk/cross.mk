# mk/cross.mk - the Cortex-M4F and Cortex-M3 images, and their runs in QEMU.
# (included by the top-level Makefile, which sets BUILD, the flags and the source lists)

# --- on the board: Cortex-M4F cross build and the loop in QEMU ----------------
ARM := arm-none-eabi-
XB := $(B)/cross$(if $(filter stm32f405,$(BOARD)),,-$(BOARD))
ARM_ARCH := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
ARM_OPT := -O3 -g -ffunction-sections -fdata-sections -fno-math-errno -ffp-contract=fast
ARM_FW_CFLAGS := $(ARM_ARCH) $(ARM_OPT) -std=c11 -DRRR_REAL_FLOAT -Wall -Wextra -Werror -Wconversion -Wshadow \
  -Wdouble-promotion -MMD -MP -Ifirmware -Ihal -fcallgraph-info=su
ARM_SIM_CFLAGS := $(ARM_ARCH) $(ARM_OPT) -std=c11 -D_DEFAULT_SOURCE -DRRR_REAL_FLOAT -Wall -Wextra -Werror -MMD -MP \
  -Ifirmware -Ihal -Isim_hal
ARM_LD_COMMON := $(ARM_ARCH) -nostartfiles --specs=nano.specs -Wl,--gc-sections
ARM_LD := $(ARM_LD_COMMON) -T $(BOARD_LD)
ARM_LD_QEMU := $(ARM_LD_COMMON) -T firmware/boards/netduinoplus2/netduinoplus2.ld
XFW_OBJ := $(FW_SRC:%.c=$(XB)/obj/%.o)
XBOARD_OBJ := $(patsubst %.c,$(XB)/obj/%.o,$(wildcard $(PLATFORM_DIR)/*.c) $(BOARD_DIR)/board.c)
XQEMU_OBJ := $(patsubst %.c,$(XB)/obj/%.o,$(PLATFORM_DIR)/startup.c $(PLATFORM_DIR)/fault.c $(wildcard sim_hal/mcu/*.c) sim_hal/plant.c)
XQEMU_HIL_OBJ := $(patsubst %.c,$(XB)/obj/%.o,$(PLATFORM_DIR)/startup.c $(PLATFORM_DIR)/fault.c firmware/boards/netduinoplus2/main.c)
# the robot the images are built for (ROBOT=, the Makefile): the model in every image, the plant
# in those that simulate it
XBOARD_OBJ += $(XB)/obj/gen/robot_model.o
XQEMU_OBJ += $(XB)/obj/gen/robot_model.o $(XB)/obj/gen/robot_plant.o
XQEMU_HIL_OBJ += $(XB)/obj/gen/robot_model.o
$(XB)/obj/gen/robot_model.o: $(ROBOT_C)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m4)  $<")
	$(Q)$(ARM)gcc $(ARM_FW_CFLAGS) -Os -c $< -o $@
$(XB)/obj/gen/robot_plant.o: $(PLANT_C)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m4)  $<")
	$(Q)$(ARM)gcc $(ARM_SIM_CFLAGS) -Os -c $< -o $@
QEMU := qemu-system-arm -M netduinoplus2 -nographic -semihosting-config enable=on,target=native -icount shift=0

# One compile rule per (target, source folder), from one template: $(call xcc,OUT,DIR,FLAGS-VAR,LABEL).
# make picks the most specific pattern, so a folder's own rule wins over firmware/'s.
define xcc
$(1)/obj/$(2)/%.o: $(2)/%.c
	@mkdir -p $$(dir $$@)
	@$$(if $$(Q),echo "  CC($(4))  $$<")
	$$(Q)$$(ARM)gcc $$($(3)) -c $$< -o $$@
endef
# What runs once or per command (set-up, configuration checks, commands, the link's codec, the
# error strings) is built for size; the tick's modules for speed: the board had 32 KiB of flash
# to stay within until the configuration moved to the chip's last sectors (make bench reports it). Each tick module's level is the one measured to buy
# the most instructions per byte (make bench's M4F counts, the board's flash; README, "The
# performance work"): -O3 where it pays (the kinematics and dynamics: -O2 costs 350 instructions
# a tick; the drive observer: -O2 costs 240, -Os 420), -O2 where -O3 buys little for its size
# (the supervision's checks: 20 instructions for 740 B; the laws, the tick's frame, the sensing:
# 5 to 35 each for 250 to 650 B; the estimator: 584 B, the room the hold probe and the drive
# observer's anchored test took). The hold probe and the laws' table are small and built for size.
# (a module is its path under firmware/, without .c; a name that is no source stops the build)
FW_COLD := runtime/runtime_config runtime/runtime_command control/gains_sampled io/link io/hal_link num/rrr_error \
  runtime/safety runtime/paper robot/model robot/kinematics_fk io/config_store control/trajectory_check runtime/probe \
  control/laws
FW_O2 := runtime/supervision control/control_pd control/control_pid runtime/runtime estimation/sense estimation/estimator
$(foreach m,$(FW_COLD) $(FW_O2),$(if $(wildcard firmware/$(m).c),,$(error mk/cross.mk: FW_COLD/FW_O2 name $(m), not a source under firmware/)))
$(FW_COLD:%=$(XB)/obj/firmware/%.o): ARM_FW_CFLAGS += -Os
$(FW_O2:%=$(XB)/obj/firmware/%.o): ARM_FW_CFLAGS += -O2
$(XB)/obj/$(PLATFORM_DIR)/main.o $(XB)/obj/$(PLATFORM_DIR)/startup.o $(XB)/obj/$(PLATFORM_DIR)/board_init.o \
  $(XB)/obj/$(PLATFORM_DIR)/board_flash.o $(XB)/obj/$(BOARD_DIR)/board.o: ARM_FW_CFLAGS += -Os
# main.c is told whose description it runs
$(XB)/obj/$(PLATFORM_DIR)/main.o: ARM_FW_CFLAGS += -DBOARD_DESC=$(BOARD_DESC)
$(eval $(call xcc,$(XB),sim_hal,ARM_SIM_CFLAGS,m4))
$(eval $(call xcc,$(XB),firmware,ARM_FW_CFLAGS,m4))

$(XB)/rrr-board.elf: $(XBOARD_OBJ) $(XFW_OBJ)
	$(Q)$(ARM)gcc $(ARM_LD) -Wl,-Map=$@.map $^ -o $@ -lm
$(XB)/rrr-qemu.elf: $(XQEMU_OBJ) $(XFW_OBJ)
	$(Q)$(ARM)gcc $(ARM_LD_QEMU) -Wl,-Map=$@.map $^ -o $@ -lm
$(XB)/rrr-qemu-hil.elf: $(XQEMU_HIL_OBJ) $(XFW_OBJ)
	$(Q)$(ARM)gcc $(ARM_LD_QEMU) -Wl,-Map=$@.map $^ -o $@ -lm

# The board's interrupt handlers, and where its indirect calls go: the HAL's operations and the laws
BOARD_STACK_ARGS := --isr SysTick_Handler --isr USART2_IRQHandler --indirect $(PLATFORM_DIR)/board_hal.c:op_ \
  --indirect 'firmware/control/laws.c:pid?_'
# make cross: the QEMU images and every board's image (BOARD= builds one board alone: board-image)
cross:
	$(ENSURE) cross
	$(Q)$(MAKE) --no-print-directory $(XB)/rrr-qemu.elf $(XB)/rrr-qemu-hil.elf
	@echo "size of the QEMU images (flash = text + data, RAM = data + bss):"
	@$(ARM)size $(XB)/rrr-qemu.elf $(XB)/rrr-qemu-hil.elf
	$(Q)for b in $(BOARDS); do $(MAKE) --no-print-directory BOARD=$$b board-image || exit 1; done
board-image:
	$(Q)$(MAKE) --no-print-directory $(XB)/rrr-board.elf
	@echo "board $(BOARD): $(XB)/rrr-board.elf (flash = text + data, RAM = data + bss; the stack from GCC's call graph, the linker keeps 8 KiB)"
	@echo "  built for the robot $(ROBOT) (FNV-1a $$(sed -n 's/.*FNV-1a \(0x[0-9a-f]*\).*/\1/p' $(ROBOT_C)); the image holds both in rrr_model_built)"
	@$(ARM)size $(XB)/rrr-board.elf | tail -1
	$(Q)python3 tools/stack_usage.py $(BOARD_STACK_ARGS) $(patsubst %.o,%.ci,$(XBOARD_OBJ) $(XFW_OBJ))

# The PD scenario and a shorter circle on the emulated MCU, compared with the host at REAL=float.
qemu-test:
	$(ENSURE) qemu-test
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory cross
	$(Q)$(MAKE) --no-print-directory REAL=float $(call variant,float)/rrr-sim
	$(Q)timeout 600 $(QEMU) -kernel $(XB)/rrr-qemu.elf 2> $(XB)/qemu-run.txt; rc=$$?; echo "qemu exit code $$rc"; [ $$rc = 0 ]
	$(Q)$(VPY) tools/compare_qemu.py $(XB)/qemu-run.txt $(call variant,float)/rrr-sim
	$(Q)$(MAKE) --no-print-directory $(call variant,double)/rrr-hil-plant
	$(Q)sh tools/qemu_hil.sh $(XB)/rrr-qemu-hil.elf $(call variant,double)/rrr-hil-plant $(call variant,float)/rrr-sim $(VPY)
	$(Q)sh tools/gdb_check.sh $(XB)/rrr-qemu.elf $(VPY)
	$(Q)$(MAKE) --no-print-directory qemu-test-m3

# The QEMU image run as it is, and nothing else: the PD step and a circle on the emulated STM32F405
# with the plant beside the loop (about 3 s). Its semihosting output less the per-tick path (P
# lines, kept in $(XB)/qemu-run.txt), then QEMU's exit code. The image ends itself (semihosting
# exit, 0 after OK); the timeout is make qemu-test's, for an image that would not.
qemu-run:
	$(ENSURE) qemu-test
	$(Q)$(MAKE) --no-print-directory $(XB)/rrr-qemu.elf
	$(Q){ timeout 600 $(QEMU) -kernel $(XB)/rrr-qemu.elf; echo $$? > $(XB)/qemu-run.rc; } 2>&1 | \
	  tee $(XB)/qemu-run.txt | grep -v '^P '; rc=$$(cat $(XB)/qemu-run.rc); echo "qemu exit code $$rc"; [ $$rc = 0 ]

# The QEMU image halted at reset with its GDB stub on 127.0.0.1:$(GDB_PORT) and gdb-multiarch
# attached (break rrr_runtime_tick, print rt->tick, ...). make qemu-test checks the same path in
# batch mode (tools/gdb_check.sh).
GDB_PORT ?= 3333
debug-qemu:
	$(ENSURE) debug-qemu
	$(Q)$(MAKE) --no-print-directory cross
	$(QEMU) -monitor none -gdb tcp:127.0.0.1:$(GDB_PORT) -S -kernel $(XB)/rrr-qemu.elf & Q=$$!; \
	  gdb-multiarch -nx -ex "target remote 127.0.0.1:$(GDB_PORT)" $(XB)/rrr-qemu.elf; kill $$Q 2>/dev/null || true

# --- Cortex-M3 (no FPU) in fixed point: the loop in QEMU's mps2-an385 ------------
XB3 := $(B)/cross-m3
M3_ARCH := -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
M3_FW_CFLAGS := $(M3_ARCH) $(ARM_OPT) -std=c11 -DRRR_REAL_FIXED -Wall -Wextra -Werror -Wconversion -Wshadow \
  -Wdouble-promotion -MMD -MP -Ifirmware -Ihal
M3_SIM_CFLAGS := $(M3_ARCH) $(ARM_OPT) -std=c11 -D_DEFAULT_SOURCE -DRRR_REAL_FIXED -Wall -Wextra -Werror -MMD -MP \
  -Ifirmware -Ihal -Isim_hal
M3_LD := $(M3_ARCH) -T sim_hal/mcu/mps2_an385/mps2_an385.ld -nostartfiles --specs=nano.specs -Wl,--gc-sections
X3FW_OBJ := $(FW_SRC:%.c=$(XB3)/obj/%.o)
X3QEMU_OBJ := $(patsubst %.c,$(XB3)/obj/%.o,$(wildcard sim_hal/mcu/mps2_an385/*.c) sim_hal/mcu/main.c \
  sim_hal/mcu/mcu_plant_hal.c sim_hal/plant.c) $(XB3)/obj/gen/robot_model.o $(XB3)/obj/gen/robot_plant.o
$(XB3)/obj/gen/robot_model.o: $(ROBOT_C)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m3)  $<")
	$(Q)$(ARM)gcc $(M3_FW_CFLAGS) -Os -c $< -o $@
$(XB3)/obj/gen/robot_plant.o: $(PLANT_C)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m3)  $<")
	$(Q)$(ARM)gcc $(M3_SIM_CFLAGS) -Os -c $< -o $@
QEMU_M3 := qemu-system-arm -M mps2-an385 -nographic -semihosting-config enable=on,target=native -icount shift=0

$(FW_COLD:%=$(XB3)/obj/firmware/%.o): M3_FW_CFLAGS += -Os
$(eval $(call xcc,$(XB3),sim_hal,M3_SIM_CFLAGS,m3))
$(eval $(call xcc,$(XB3),firmware,M3_FW_CFLAGS,m3))
$(XB3)/rrr-qemu-m3.elf: $(X3QEMU_OBJ) $(X3FW_OBJ)
	$(Q)$(ARM)gcc $(M3_LD) -Wl,-Map=$@.map $^ -o $@ -lm

cross-m3:
	$(ENSURE) cross-m3
	$(Q)$(MAKE) --no-print-directory $(XB3)/rrr-qemu-m3.elf
	@$(ARM)size $(XB3)/rrr-qemu-m3.elf

# The same two scenarios on an emulated Cortex-M3 in fixed point, compared with the host's
# REAL=fixed build (the same integer arithmetic: the paths agree to the plant's rounding).
qemu-test-m3:
	$(ENSURE) qemu-test
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory cross-m3
	$(Q)$(MAKE) --no-print-directory REAL=fixed $(call variant,fixed)/rrr-sim
	$(Q)timeout 900 $(QEMU_M3) -kernel $(XB3)/rrr-qemu-m3.elf 2> $(XB3)/qemu-run.txt; rc=$$?; echo "qemu (m3) exit code $$rc"; [ $$rc = 0 ]
	$(Q)$(VPY) tools/compare_qemu.py $(XB3)/qemu-run.txt $(call variant,fixed)/rrr-sim 1e-6


# --- on a real board: flashing (OpenOCD with an ST-LINK, or the F405's USB DFU bootloader) ----
# `make -n flash` and `make -n flash-dfu` print the exact commands without running them.
OPENOCD_CFG ?= -f interface/stlink.cfg -f target/stm32f4x.cfg
DFU_ID ?= 0483:df11
$(XB)/rrr-board.bin: $(XB)/rrr-board.elf
	$(Q)$(ARM)objcopy -O binary $< $@
flash:
	$(ENSURE) flash
	$(Q)$(MAKE) --no-print-directory $(XB)/rrr-board.elf
	openocd $(OPENOCD_CFG) -c "program $(XB)/rrr-board.elf verify reset exit"
flash-dfu:
	$(ENSURE) flash-dfu
	$(Q)$(MAKE) --no-print-directory $(XB)/rrr-board.bin
	dfu-util -d $(DFU_ID) -a 0 -s 0x08000000:leave -D $(XB)/rrr-board.bin
# make test's check of both paths without a board: OpenOCD parses its configuration (and stops
# before it looks for the adapter), dfu-util runs, the image converts, the dry runs print the commands
check-flash:
	$(ENSURE) test
	$(Q)sh tools/flash_check.sh "$(MAKE)" $(XB)
