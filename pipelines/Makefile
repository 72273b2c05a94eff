# The pipeline: scene -> mesh -> run -> fragments -> debris -> stats.
#
#   make -C pipelines demo                 the default scene, end to end
#   make -C pipelines run SCENE=../scenes/mock_holt_test2.toml
#   make -C pipelines run SCENE=... MPI=4 THREADS=2   the solver on 4 ranks x 2 threads (MPIRUN: the launcher, called with -np)
#
# Each stage depends on its input file and on a stamp of its own sections of the
# scene, so editing [subgrid] reruns subgrid and stats and nothing else. Every
# program writes to a temporary name and renames when complete, so an
# interrupted run never leaves an output that make takes as finished.
# Stages whose program is not built yet are skipped (and said so).
# See pipelines/README.md.

SCENE ?= ../scenes/default.toml
BUILD ?= ../build
NAME  := $(basename $(notdir $(SCENE)))
WORK  ?= work/$(NAME)
THREADS ?= 0
# Under make -j the stages of several runs share the cores; libgomp's default lets a waiting
# thread spin, and two spinning processes on the same cores slow each other down tenfold or
# more (docs/performance/README.md, "Distributed runs on this machine"). So under -j, unless the
# environment sets OMP_WAIT_POLICY or GOMP_SPINCOUNT, OpenMP threads sleep at once while they
# wait (GOMP_SPINCOUNT=0; no number changes, a run alone on the machine is about 10% slower that
# way); without -j they spin as long as libgomp's default (300,000; make decides only when a
# recipe runs, and an empty OMP_WAIT_POLICY would be an invalid value to libgomp).
ifeq ($(origin OMP_WAIT_POLICY)$(origin GOMP_SPINCOUNT),undefinedundefined)
GOMP_SPINCOUNT = $(if $(filter-out -j1,$(filter -j%,$(MAKEFLAGS))),0,300000)
export GOMP_SPINCOUNT
endif
PY := /usr/bin/python3
STAMP := $(PY) section_stamp.py

MESHER   := $(BUILD)/mesher/mesher
SOLVER   := $(BUILD)/solver/solver
FRAGFIND := $(BUILD)/fragfind/fragfind
SUBGRID  := $(BUILD)/subgrid/subgrid
STATS    := $(BUILD)/stats/stats
# The picture of the fragments (ParaView on a virtual X server; scripts/setup installs both).
PVPYTHON := $(shell command -v pvpython 2>/dev/null)

# The stages that exist, in order.
STAGES := $(WORK)/mesh.h5
ifneq ($(wildcard $(SOLVER)),)
STAGES += $(WORK)/run.h5
ifneq ($(wildcard $(FRAGFIND)),)
STAGES += $(WORK)/fragments.h5
ifneq ($(PVPYTHON),)
STAGES += $(WORK)/fragments.png
endif
ifneq ($(wildcard $(SUBGRID)),)
STAGES += $(WORK)/debris.h5
ifneq ($(wildcard $(STATS)),)
STAGES += $(WORK)/stats/summary.txt
endif
endif
endif
endif

.PHONY: all demo run FORCE clean test1 test2 test5 reprocess ensemble sensitivity validate-test5 pareto stability
.DELETE_ON_ERROR:
.SECONDARY:

all: run
demo: run
run: $(STAGES)
	@echo "pipeline $(NAME): results in $(WORK)/"
	@for f in $(STAGES); do echo "  $$f"; done
	@test -n "$(wildcard $(SOLVER))" || echo "  (solver not built yet: the pipeline stops after the mesh)"
	@test -n "$(PVPYTHON)" || echo "  (pvpython not found: no fragments.png; scripts/setup installs it)"

$(WORK):
	mkdir -p $@

# Stamps: rewritten only when their sections change (make re-reads their times).
$(WORK)/%.stamp: FORCE | $(WORK)
	@$(STAMP) $(SCENE) $(SECTIONS_$*) > $@.new
	@cmp -s $@.new $@ || mv $@.new $@
	@rm -f $@.new

SECTIONS_mesh     := scene part explosive mesh domain boundary probe materials
SECTIONS_solver   := solver fracture
SECTIONS_fragfind := fragfind
SECTIONS_subgrid  := subgrid
SECTIONS_stats    := stats

# In a sweep (TIMED_OPTS=--keep-going) the mesher runs timed too: a scene that every tool
# refuses (a key out of its declared range) stops at the mesher, and the solver, finding no
# mesh, records the refusal (exit code 3) as that run's result.
$(WORK)/mesh.h5: $(WORK)/mesh.stamp $(MESHER) | $(WORK)
	$(if $(TIMED_OPTS),$(call TIMED,mesher)) $(MESHER) $(SCENE) $(MESH_ARGS) -o $@ --force --quiet --threads $(THREADS)

# The solver, fragfind and subgrid run under timed.py, which records their exit code,
# wall and CPU time in <stage>.time (read by pareto and stability); TIMED_OPTS=--keep-going
# makes a failed run a result instead of an error (the stability sweep).
TIMED = $(PY) timed.py $(WORK)/$(1).time $(TIMED_OPTS) --

# MPI=N runs the solver on N ranks (mpirun -np N, THREADS threads each; a build with
# FRAG_MPI; solver/README.md, "Distributed runs (MPI)"); MPIRUN names the launcher. Open
# MPI's switches that let root run it are set (other MPIs ignore them); more ranks than
# cores also need OMPI_MCA_rmaps_base_oversubscribe=1 in the environment.
MPI ?=
MPIRUN ?= mpirun
SOLVER_LAUNCH = $(if $(MPI),env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 $(MPIRUN) -np $(MPI))

$(WORK)/run.h5: $(WORK)/mesh.h5 $(WORK)/solver.stamp $(SOLVER)
	$(call TIMED,solver) $(SOLVER_LAUNCH) $(SOLVER) $(WORK)/mesh.h5 --scene $(SCENE) -o $@ --force --quiet --threads $(THREADS)

# The run fragfind reads: this pipeline's, or an existing one (reprocess).
RUN_INPUT ?= $(WORK)/run.h5
$(WORK)/fragments.h5: $(RUN_INPUT) $(WORK)/fragfind.stamp $(FRAGFIND)
	$(call TIMED,fragfind) $(FRAGFIND) $(RUN_INPUT) --scene $(SCENE) -o $@ --force --quiet --threads $(THREADS)

# The fragments coloured by id on the deformed casing (like the paper's Fig. 8).
$(WORK)/fragments.png: $(WORK)/fragments.h5 render_fragments.py
	$(PVPYTHON) render_fragments.py $(WORK)/fragments.xdmf $@ > /dev/null

$(WORK)/debris.h5: $(WORK)/fragments.h5 $(WORK)/subgrid.stamp $(SUBGRID)
	$(call TIMED,subgrid) $(SUBGRID) $(WORK)/fragments.h5 --scene $(SCENE) -o $@ --force --quiet --threads $(THREADS)

# stats writes summary.txt last: its presence means the folder is complete.
$(WORK)/stats/summary.txt: $(WORK)/debris.h5 $(WORK)/fragments.h5 $(WORK)/stats.stamp $(STATS)
	$(STATS) $(WORK)/fragments.h5 $(WORK)/debris.h5 --scene $(SCENE) -o $(WORK)/stats --force --quiet

# ---- Studies (see README.md)

# The paper's experiments; RES=0.002 (m) sets the element size (default: the scene's, 2 mm).
# MODE=faces runs the scene's variant in the faces fracture mode (cracks along element
# faces): the same scene with [fracture] mode = "faces", written by scene_with.py into the
# work folder work/<scene>-faces[-RES]; without MODE, the scene itself (the conversion
# mode, the paper's method).
MESH_ARGS := $(if $(RES),--size $(RES))
PAPER_WORK = work/$(1)$(if $(MODE),-$(MODE))$(if $(RES),-$(RES))
define paper_run
	$(if $(MODE),@mkdir -p $(call PAPER_WORK,$(1)) && $(PY) scene_with.py ../scenes/$(1).toml 'fracture.mode="$(MODE)"' > $(call PAPER_WORK,$(1))/scene.new && { cmp -s $(call PAPER_WORK,$(1))/scene.new $(call PAPER_WORK,$(1))/scene.toml || mv $(call PAPER_WORK,$(1))/scene.new $(call PAPER_WORK,$(1))/scene.toml; } && rm -f $(call PAPER_WORK,$(1))/scene.new)
	$(MAKE) run SCENE=$(if $(MODE),$(call PAPER_WORK,$(1))/scene.toml,../scenes/$(1).toml) MESH_ARGS="$(MESH_ARGS)" $(if $(or $(RES),$(MODE)),WORK=$(call PAPER_WORK,$(1)))
endef
test1:
	$(call paper_run,mock_holt_test1)
test2:
	$(call paper_run,mock_holt_test2)
test5:
	$(call paper_run,mock_holt_test5)

# An existing run with new fragfind or subgrid settings (SCENE, else the scene
# recorded in the run): the solver is not run again.
reprocess:
	@test -n "$(RUN)" || { echo "usage: make reprocess RUN=path/to/run.h5 [SCENE=new.toml]"; exit 2; }
	$(if $(filter command line,$(origin SCENE)),,$(MAKE) $(RUN_INPUT_SCENE) RUN=$(RUN))
	$(MAKE) $(lastword $(STAGES:$(WORK)/%=$(dir $(RUN))reprocess/%)) \
	  RUN_INPUT=$(RUN) WORK=$(dir $(RUN))reprocess $(if $(filter command line,$(origin SCENE)),,SCENE=$(RUN_INPUT_SCENE))
RUN_INPUT_SCENE = $(dir $(RUN))reprocess/recorded_scene.toml
$(dir $(RUN))reprocess/recorded_scene.toml: $(RUN)
	mkdir -p $(@D)
	$(PY) -c "import h5py, sys; t = h5py.File(sys.argv[1], 'r')['provenance'].attrs['scene_text']; sys.stdout.write(t.decode() if isinstance(t, bytes) else t)" $(RUN) > $@.tmp
	mv $@.tmp $@

# N runs of the scene with Weibull seeds 1..N, side by side under make -j, into one stats call.
N ?= 4
ENS := work/$(NAME)-ensemble
SEEDS := $(shell seq 1 $(N))
ensemble: $(foreach s,$(SEEDS),$(ENS)/seed_$(s)/debris.h5)
	$(STATS) $(foreach s,$(SEEDS),$(ENS)/seed_$(s)/fragments.h5 $(ENS)/seed_$(s)/debris.h5) \
	  --scene $(SCENE) -o $(ENS)/stats --force --quiet
	@echo "ensemble of $(N): $(ENS)/stats/"
$(ENS)/seed_%/scene.toml: $(SCENE)
	mkdir -p $(@D)
	$(PY) scene_with.py $(SCENE) scene.seed=$* > $@.tmp && mv $@.tmp $@
$(ENS)/seed_%/debris.h5: $(ENS)/seed_%/scene.toml FORCE
	$(MAKE) --no-print-directory $@ SCENE=$< WORK=$(ENS)/seed_$*

# Sub-grid result for K_f = 50, 100, 150 MPa m^1/2 from one solver run (K_f does not
# touch the solver), and for two Weibull shapes (which do: one run each).
KF ?= 50 100 150
SHAPES ?= 2.0 8.0
SENS := work/$(NAME)-sensitivity
comma := ,
sensitivity: $(foreach k,$(KF),$(SENS)/kf_$(k)/debris.h5) $(foreach s,$(SHAPES),$(SENS)/shape_$(s)/debris.h5)
	$(STATS) $(foreach k,$(KF),$(WORK)/fragments.h5 $(SENS)/kf_$(k)/debris.h5) --scene $(SCENE) -o $(SENS)/stats_kf --force --quiet
	$(STATS) $(foreach s,$(SHAPES),$(SENS)/shape_$(s)/fragments.h5 $(SENS)/shape_$(s)/debris.h5) --scene $(SCENE) -o $(SENS)/stats_shape --force --quiet
	$(PY) fits_table.py $(SENS)/sensitivity.csv $(SENS)/stats_kf:$(subst $(eval) ,$(comma),$(KF:%=kf_%)) \
	  $(SENS)/stats_shape:$(subst $(eval) ,$(comma),$(SHAPES:%=shape_%))
	@echo "sensitivity: $(SENS)/stats_kf/ and $(SENS)/stats_shape/, table $(SENS)/sensitivity.csv"
$(SENS)/kf_%/debris.h5: $(WORK)/fragments.h5 $(SUBGRID)
	mkdir -p $(@D)
	$(PY) timed.py $(@D)/subgrid.time -- $(SUBGRID) $(WORK)/fragments.h5 --scene $(SCENE) --fracture-toughness "$* MPa m^1/2" -o $@ --force --quiet
# SENS_EDITS: more edits of the shape runs' scenes (e.g. 'subgrid.power_law_exponent=1.6'
# where a shape leaves too few fragments to fit the children's power law).
SENS_EDITS ?=
$(SENS)/shape_%/scene.toml: $(SCENE) FORCE
	@mkdir -p $(@D)
	@$(PY) scene_with.py $(SCENE) fracture.weibull_shape=$* $(SENS_EDITS) > $@.new
	@cmp -s $@.new $@ || mv $@.new $@
	@rm -f $@.new
$(SENS)/shape_%/debris.h5: $(SENS)/shape_%/scene.toml FORCE
	$(MAKE) --no-print-directory $@ SCENE=$< WORK=$(SENS)/shape_$*

# Test 5 expansion (validation, not in CI): the scene in a sector (SECTOR degrees, at RES m
# or the scene's 2 mm), probe at 178 mm: CSV and PNG under docs/validation/.
SECTOR ?= 45
VAL := work/test5-sector$(SECTOR)$(if $(RES),-$(RES))
validate-test5: $(VAL)/scene.toml
	$(MAKE) --no-print-directory $(VAL)/run.h5 SCENE=$< WORK=$(VAL) MESH_ARGS="$(MESH_ARGS)"
	$(PY) expansion.py $(VAL)/run.h5 z178 ../docs/validation/test5_sector$(SECTOR)$(if $(RES),_$(RES))
$(VAL)/scene.toml: ../scenes/mock_holt_test5.toml
	mkdir -p $(@D)
	$(PY) scene_with.py $< 'domain.kind="sector"' 'domain.sector_angle="$(SECTOR) deg"' > $@.tmp && mv $@.tmp $@

# ---- The speed-accuracy chart (validation, not in CI; README.md). Test 5 at each element
# size of T5_SIZES (mm) in each domain of T5_DOMAINS, and Test 2 in a 90 degree sector at
# each size of T2_SIZES, with wall_elements = round(WALL_MM / size) so the elements stay
# about cubic. Charts and CSV: $(RESULTS)/pareto_test5.* and pareto_test2.*
T5_DOMAINS ?= sector45 sector90 axi
T5_SIZES ?= 3.0 2.6 2.3 2.0
T2_SIZES ?= 3.0 2.5 2.0
WALL_MM := 19.05
PARETO ?= work/pareto
RESULTS ?= work/results
# A domain: its scene and the edits that turn it into that domain. The 2D axisymmetric
# scene has its own file; it answers the expansion question only (a ring cannot break
# up around the circumference), so its damage conversion is off.
DOMAIN_SCENE_sector45 := ../scenes/mock_holt_test5.toml
DOMAIN_EDITS_sector45 := 'domain.kind="sector"' 'domain.sector_angle="45 deg"'
DOMAIN_SCENE_sector90 := ../scenes/mock_holt_test5.toml
DOMAIN_EDITS_sector90 := 'domain.kind="sector"' 'domain.sector_angle="90 deg"'
DOMAIN_SCENE_full3d := ../scenes/mock_holt_test5.toml
DOMAIN_EDITS_full3d := 'domain.kind="full3d"'
DOMAIN_SCENE_axi := ../scenes/mock_holt_test5_axi.toml
DOMAIN_EDITS_axi := 'fracture.convert_on_damage=false'
wall_elements = $(shell awk 'BEGIN { printf "%d", $(WALL_MM) / $(1) + 0.5 }')
# T5_SEEDS: the first domain at the coarsest size with other Weibull seeds (folders
# t5-<domain>+seed<N>-<size>): the scatter that fracture alone gives, to read the errors against.
T5_SEEDS ?= 2 3
T5_SEED_DOMAIN := $(firstword $(T5_DOMAINS))
T5_SEED_SIZE := $(lastword $(shell printf '%s\n' $(T5_SIZES) | sort -g))
T5_DIRS := $(foreach d,$(T5_DOMAINS),$(foreach s,$(T5_SIZES),$(PARETO)/t5-$(d)-$(s))) \
  $(foreach n,$(T5_SEEDS),$(PARETO)/t5-$(T5_SEED_DOMAIN)+seed$(n)-$(T5_SEED_SIZE))
T2_DIRS := $(foreach s,$(T2_SIZES),$(PARETO)/t2-sector90-$(s))
T2_FINEST := $(PARETO)/t2-sector90-$(firstword $(shell printf '%s\n' $(T2_SIZES) | sort -g))

# KS_LOWER: the lower masses (grain) of the Test 2 distances: 1 (the experiments' recovery
# limit) and 10 (above the pile-up at the element mass of every size here).
KS_LOWER ?= 1 10
pareto: $(T5_DIRS:%=%/run.h5) $(foreach g,$(KS_LOWER),$(T2_DIRS:%=%/ks$(g)/summary.txt)) | $(RESULTS)
	$(PY) pareto.py test5 $(RESULTS)/pareto_test5 $(T5_DIRS)
	$(PY) pareto.py test2 $(RESULTS)/pareto_test2 $(subst $(eval) ,$(comma),$(KS_LOWER)) $(T2_DIRS)
	@echo "pareto: $(RESULTS)/pareto_test5.{csv,png} and $(RESULTS)/pareto_test2.{csv,png}"
$(RESULTS):
	mkdir -p $@

# scene.toml of a run folder <test>-<domain>-<size>: the domain's scene (Test 2's for t2)
# at that size. pareto_scene(FOLDER, SCENE, EDITS, SIZE)
# Rewritten only when its content changes (so a changed edit list reruns what it touches).
define pareto_scene
$(1)/scene.toml: $(2) FORCE
	@mkdir -p $$(@D)
	@$$(PY) scene_with.py $(2) $(3) 'mesh.size="$(4) mm"' 'mesh.wall_elements=$$(call wall_elements,$(4))' > $$@.new
	@cmp -s $$@.new $$@ || mv $$@.new $$@
	@rm -f $$@.new
endef
$(foreach d,$(T5_DOMAINS),$(foreach s,$(T5_SIZES),$(eval $(call pareto_scene,$(PARETO)/t5-$(d)-$(s),$(DOMAIN_SCENE_$(d)),$(DOMAIN_EDITS_$(d)),$(s)))))
$(foreach n,$(T5_SEEDS),$(eval $(call pareto_scene,$(PARETO)/t5-$(T5_SEED_DOMAIN)+seed$(n)-$(T5_SEED_SIZE),$(DOMAIN_SCENE_$(T5_SEED_DOMAIN)),$(DOMAIN_EDITS_$(T5_SEED_DOMAIN)) 'scene.seed=$(n)',$(T5_SEED_SIZE))))
# T2_EDITS: more edits of the Test 2 scenes (e.g. 'subgrid.power_law_exponent=1.6' for runs
# too coarse to fit the children's power law).
T2_EDITS ?=
# The speed-accuracy runs of Test 2 stop at 100 us, as recorded (the scene runs on to 400 us).
$(foreach s,$(T2_SIZES),$(eval $(call pareto_scene,$(PARETO)/t2-sector90-$(s),../scenes/mock_holt_test2.toml,$(DOMAIN_EDITS_sector90) 'solver.end_time="100 us"' $(T2_EDITS),$(s))))

# A Test 5 run the solver stops (numerical failure) is a row of the chart marked failed.
$(PARETO)/t5-%/run.h5: $(PARETO)/t5-%/scene.toml FORCE
	$(MAKE) --no-print-directory $@ SCENE=$< WORK=$(@D) TIMED_OPTS=--keep-going
$(PARETO)/t2-%/stats/summary.txt: $(PARETO)/t2-%/scene.toml FORCE
	$(MAKE) --no-print-directory $@ SCENE=$< WORK=$(PARETO)/t2-$*
# Test 2's reference: the finest run's pieces after sub-grid; each run's distance to it by stats.
$(PARETO)/t2-reference.csv: $(T2_FINEST)/stats/summary.txt
	$(PY) pareto.py reference $(T2_FINEST)/stats/stats.h5 subgrid $@
# ks<G>/: stats of the run against that reference with lower_mass G grain. ks_run(G)
define ks_run
$(PARETO)/t2-%/ks$(1)/scene.toml: $(PARETO)/t2-%/scene.toml
	mkdir -p $$(@D)
	$$(PY) scene_with.py $$< 'stats.reference_data="$$(abspath $$(PARETO)/t2-reference.csv)"' \
	  'stats.reference_label="finest run"' 'stats.plot_formats=[]' 'stats.lower_mass="$(1) grain"' > $$@.tmp && mv $$@.tmp $$@
$(PARETO)/t2-%/ks$(1)/summary.txt: $(PARETO)/t2-%/ks$(1)/scene.toml $(PARETO)/t2-%/stats/summary.txt $(PARETO)/t2-reference.csv
	$$(STATS) $$(PARETO)/t2-$$*/fragments.h5 $$(PARETO)/t2-$$*/debris.h5 --scene $$< -o $$(@D) --force --quiet
endef
$(foreach g,$(KS_LOWER),$(eval $(call ks_run,$(g))))

# ---- The stability sweep (validation, not in CI; README.md): the coarse Test 5 sector
# (STAB_SIZE mm, 45 degrees) with one [solver] key at a time set to each of its values.
# A run is failed (exit code 4), inaccurate (energy error over ENERGY_BOUND or terminal
# velocity off the baseline's by more than VELOCITY_BOUND) or stable. Failed runs do not
# stop the sweep (timed.py --keep-going records the exit code).
STAB_SIZE ?= 4.0
DT_FACTOR ?= 0.3 0.5 0.8 0.9 1.0 1.1 1.2
HOURGLASS ?= 0 0.01 0.02 0.1 0.2 0.4 0.6 0.8 1.0
Q_LINEAR ?= 0 0.02 0.1 0.2 0.5 1.0
Q_QUADRATIC ?= 0 0.5 1.0 2.0 3.0 4.0 8.0
ENERGY_BOUND ?= 0.01
VELOCITY_BOUND ?= 0.05
STAB ?= work/stability
# STAB_SEEDS: the baseline with other Weibull seeds (scene.seed): the scatter that fracture
# alone gives, the noise floor of the velocity bound. STAB_EXTRA: more runs, each
# key-value of another [solver] key or section.key-value (e.g. dt_floor-1e-3).
STAB_SEEDS ?= 2 3 4
STAB_EXTRA ?=
STAB_RUNS := $(foreach v,$(DT_FACTOR),dt_factor-$(v)) $(foreach v,$(HOURGLASS),hourglass-$(v)) \
  $(foreach v,$(Q_LINEAR),q_linear-$(v)) $(foreach v,$(Q_QUADRATIC),q_quadratic-$(v)) \
  $(foreach v,$(STAB_SEEDS),scene.seed-$(v)) $(STAB_EXTRA)
stability: $(STAB)/baseline/solver.time $(STAB_RUNS:%=$(STAB)/%/solver.time) | $(RESULTS)
	$(PY) stability.py $(RESULTS)/stability $(ENERGY_BOUND) $(VELOCITY_BOUND) $(STAB)/baseline $(STAB_RUNS:%=$(STAB)/%)
	@echo "stability: $(RESULTS)/stability.{csv,png}"
# STAB_EDITS: edits of the baseline itself (e.g. 'fracture.enabled=false').
STAB_EDITS ?=
$(eval $(call pareto_scene,$(STAB)/baseline,../scenes/mock_holt_test5.toml,$(DOMAIN_EDITS_sector45) $(STAB_EDITS),$(STAB_SIZE)))
$(STAB)/%/scene.toml: $(STAB)/baseline/scene.toml
	mkdir -p $(@D)
	$(PY) scene_with.py $< '$(call stab_key,$*)=$(patsubst $(firstword $(subst -, ,$*))-%,%,$*)' > $@.tmp && mv $@.tmp $@
stab_key = $(if $(findstring .,$(firstword $(subst -, ,$(1)))),,solver.)$(firstword $(subst -, ,$(1)))
$(STAB)/%/solver.time: $(STAB)/%/scene.toml
	$(MAKE) --no-print-directory $(@D)/run.h5 SCENE=$< WORK=$(@D) TIMED_OPTS=--keep-going

clean:
	rm -rf work
include fracture.mk
include experiments.mk
