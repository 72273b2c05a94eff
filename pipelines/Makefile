# The pipeline: scene -> mesh -> run -> fragments -> debris -> stats.
#
#   make -C pipelines demo                 the default scene, end to end
#   make -C pipelines run SCENE=../scenes/mock_holt_test2.toml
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
PY := /usr/bin/python3
STAMP := $(PY) section_stamp.py

MESHER   := $(BUILD)/mesher/mesher
SOLVER   := $(BUILD)/solver/solver
FRAGFIND := $(BUILD)/fragfind/fragfind
SUBGRID  := $(BUILD)/subgrid/subgrid
STATS    := $(BUILD)/stats/stats

# The stages that exist, in order.
STAGES := $(WORK)/mesh.h5
ifneq ($(wildcard $(SOLVER)),)
STAGES += $(WORK)/run.h5
ifneq ($(wildcard $(FRAGFIND)),)
STAGES += $(WORK)/fragments.h5
ifneq ($(wildcard $(SUBGRID)),)
STAGES += $(WORK)/debris.h5
ifneq ($(wildcard $(STATS)),)
STAGES += $(WORK)/stats/summary.txt
endif
endif
endif
endif

.PHONY: all demo run FORCE clean
.DELETE_ON_ERROR:

all: run
demo: run
run: $(STAGES)
	@echo "pipeline $(NAME): results in $(WORK)/"
	@for f in $(STAGES); do echo "  $$f"; done
	@test -n "$(wildcard $(SOLVER))" || echo "  (solver not built yet: the pipeline stops after the mesh)"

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

$(WORK)/mesh.h5: $(WORK)/mesh.stamp $(MESHER) | $(WORK)
	$(MESHER) $(SCENE) -o $@ --force --quiet --threads $(THREADS)

$(WORK)/run.h5: $(WORK)/mesh.h5 $(WORK)/solver.stamp $(SOLVER)
	$(SOLVER) $(WORK)/mesh.h5 --scene $(SCENE) -o $@ --force --quiet --threads $(THREADS)

$(WORK)/fragments.h5: $(WORK)/run.h5 $(WORK)/fragfind.stamp $(FRAGFIND)
	$(FRAGFIND) $(WORK)/run.h5 --scene $(SCENE) -o $@ --force --quiet --threads $(THREADS)

$(WORK)/debris.h5: $(WORK)/fragments.h5 $(WORK)/subgrid.stamp $(SUBGRID)
	$(SUBGRID) $(WORK)/fragments.h5 --scene $(SCENE) -o $@ --force --quiet --threads $(THREADS)

# stats writes summary.txt last: its presence means the folder is complete.
$(WORK)/stats/summary.txt: $(WORK)/debris.h5 $(WORK)/fragments.h5 $(WORK)/stats.stamp $(STATS)
	$(STATS) $(WORK)/fragments.h5 $(WORK)/debris.h5 --scene $(SCENE) -o $(WORK)/stats --force --quiet

clean:
	rm -rf work
