# Fracture validation runs (issue 4, Validation; not in CI), included by Makefile.
# Results (CSV, PNG) under docs/validation/, described in docs/validation/README.md.
#
#   nice -n 10 make -C pipelines validate-test5-cracks THREADS=1
#   nice -n 10 make -C pipelines validate-test2-separation THREADS=1
#   nice -n 10 make -C pipelines validate-test2-faces THREADS=1 [RES=0.0015 WALL=13 SEED=2]
#   nice -n 10 make -C pipelines validate-test2-modes THREADS=1 (both modes, the unrolled surfaces)
#
# Both run the paper's scene in a sector (FRAC_SECTOR degrees, 45 by default;
# RES=0.002 sets the element size, default the scene's 2 mm, and WALL=N the elements
# through the wall, default the scene's 10 (RES=0.003 WALL=6, RES=0.0015 WALL=13 keep
# the elements near cubes in the 19 mm wall of Test 2); SEED=N the scene's seed,
# which draws the Weibull factors or the flaw field, default the scene's 1) through
# fracture_scene.py (scene_with.py's edits, snapshot times, probe rings), the
# mesher and the solver of Makefile's stages; the solver's wall time goes to
# solver_wall.txt in the run's folder when the run is made.

FRAC_SECTOR ?= 45
FRAC_SUFFIX := -sector$(FRAC_SECTOR)$(if $(RES),-$(RES))$(if $(WALL),-wall$(WALL))$(if $(SEED),-seed$(SEED))
FRAC_MESH_ARGS := $(MESH_ARGS)$(if $(WALL), --wall-elements $(WALL))
FRAC_DOC := ../docs/validation
FRAC_DOMAIN := 'domain.kind="sector"' 'domain.sector_angle="$(FRAC_SECTOR) deg"'
FRAC_FIELDS := 'solver.output_fields=["eps_p", "eps_p_rate", "pressure", "von_mises"]'

# $(call frac_run,DIR): mesh and run of DIR/scene.toml, timing the solver.
define frac_run
$(MAKE) --no-print-directory $(1)/mesh.h5 SCENE=$(1)/scene.toml WORK=$(1) MESH_ARGS="$(FRAC_MESH_ARGS)"
touch $(1)/.before
s=$$(date +%s); $(MAKE) --no-print-directory $(1)/run.h5 SCENE=$(1)/scene.toml WORK=$(1) MESH_ARGS="$(FRAC_MESH_ARGS)" || exit 1; \
  if [ $(1)/run.h5 -nt $(1)/.before ]; then echo "$$(( $$(date +%s) - s )) s (mesh ready; THREADS=$(THREADS))" > $(1)/solver_wall.txt; fi
endef

.PHONY: validate-test5-cracks validate-test2-separation

# ---- Test 5: the first cracks in 127-254 mm, snapshots at the paper's frames (31, 39,
# 48, 64, 73 us after the front enters) and every T5_DENSE_STEP us over T5_DENSE (us after
# entry) around the first failures; probe rings every 16 mm over the window.
T5_DENSE ?= 30:56
T5_DENSE_STEP ?= 1
T5_PROBES := 111,127,143,159,175,191,207,223,239,254,270
T5C := work/test5-cracks$(FRAC_SUFFIX)
validate-test5-cracks: $(T5C)/scene.toml
	$(call frac_run,$(T5C))
	$(PY) fracture_cracks.py $(T5C)/run.h5 $(FRAC_DOC)/test5_cracks$(subst -,_,$(FRAC_SUFFIX))
$(T5C)/scene.toml: ../scenes/mock_holt_test5.toml fracture_scene.py fracture.mk
	mkdir -p $(@D)
	$(PY) fracture_scene.py $< --after-entry 31,39,48,64,73 --every $(T5_DENSE):$(T5_DENSE_STEP) \
	  --probes $(T5_PROBES) $(FRAC_DOMAIN) $(FRAC_FIELDS) > $@.tmp && mv $@.tmp $@

# ---- Test 2: separation of the fragments. Snapshots and fragfind at T2_TIMES (us after
# initiation) to T2_END; the same run without the Weibull factors beside it (the paper's
# Fig. 2), both drawn at T2_EARLY (cracks forming) and at the end. `make -j2` runs the two
# solver runs side by side.
T2_END ?= 400
T2_TIMES ?= $(shell seq 40 10 $(T2_END))
T2_EARLY ?= 60
T2W := work/test2-weibull$(FRAC_SUFFIX)
T2N := work/test2-noweibull$(FRAC_SUFFIX)
T2_OUT := $(FRAC_DOC)/test2$(subst -,_,$(FRAC_SUFFIX))
frac_comma := ,
frac_empty :=
frac_space := $(frac_empty) $(frac_empty)
T2SEP_EDITS = $(FRAC_DOMAIN) $(FRAC_FIELDS) 'solver.end_time="$(T2_END) us"' $(if $(SEED),'scene.seed=$(SEED)') \
  'solver.output_times=[$(subst _, ,$(subst $(frac_space),$(frac_comma),$(foreach t,$(T2_TIMES),"$(t)_us")))]'
.PHONY: frac-run-test2-weibull frac-run-test2-noweibull
frac-run-test2-weibull: $(T2W)/scene.toml
	$(call frac_run,$(T2W))
frac-run-test2-noweibull: $(T2N)/scene.toml
	$(call frac_run,$(T2N))
validate-test2-separation: frac-run-test2-weibull frac-run-test2-noweibull
	$(MAKE) --no-print-directory $(T2W)/fragments_times.h5 $(T2N)/fragments_times.h5
	$(PY) fracture_separation.py $(T2W)/fragments_times.h5 $(T2W)/run.h5 $(T2_OUT)_separation 10 $(T2W)/solver_wall.txt
	$(PY) fracture_separation.py $(T2N)/fragments_times.h5 $(T2N)/run.h5 $(T2_OUT)_separation_noweibull 10 $(T2N)/solver_wall.txt
	$(PY) fracture_compare.py $(T2_OUT)_weibull_vs_mesh --early $(T2_EARLY) \
	  "Weibull factors" $(T2W)/run.h5 $(T2W)/fragments_times.h5 \
	  "no Weibull factors" $(T2N)/run.h5 $(T2N)/fragments_times.h5
$(T2W)/scene.toml: ../scenes/mock_holt_test2.toml fracture_scene.py fracture.mk
	mkdir -p $(@D)
	$(PY) fracture_scene.py $< $(T2SEP_EDITS) > $@.tmp && mv $@.tmp $@
$(T2N)/scene.toml: ../scenes/mock_holt_test2.toml fracture_scene.py fracture.mk
	mkdir -p $(@D)
	$(PY) fracture_scene.py $< $(T2SEP_EDITS) 'fracture.weibull=false' > $@.tmp && mv $@.tmp $@
# ---- Test 2 in the faces mode (issue 14): the Weibull run's scene, snapshots and
# fragfind times with [fracture] mode = "faces" (cracks along element faces, flaws
# per face); FACES_EDITS adds edits (a variant, e.g. 'fracture.damage_per_crack=false')
# and FACES_TAG names it in the folder and the files.
T2F := work/test2-faces$(FACES_TAG)$(FRAC_SUFFIX)
.PHONY: frac-run-test2-faces validate-test2-faces
frac-run-test2-faces: $(T2F)/scene.toml
	$(call frac_run,$(T2F))
validate-test2-faces: frac-run-test2-faces
	$(MAKE) --no-print-directory $(T2F)/fragments_times.h5
	$(PY) fracture_separation.py $(T2F)/fragments_times.h5 $(T2F)/run.h5 \
	  $(FRAC_DOC)/test2_faces$(subst -,_,$(FACES_TAG)$(FRAC_SUFFIX))_separation 10 $(T2F)/solver_wall.txt
# Both modes side by side at the same RES, WALL and SEED: the unrolled outer surface
# (damage early and at the end, fragments at the end) of each.
.PHONY: validate-test2-modes
validate-test2-modes: frac-run-test2-weibull frac-run-test2-faces
	$(MAKE) --no-print-directory $(T2W)/fragments_times.h5 $(T2F)/fragments_times.h5
	$(PY) fracture_compare.py $(FRAC_DOC)/test2_modes$(subst -,_,$(FACES_TAG)$(FRAC_SUFFIX)) --early $(T2_EARLY) \
	  "conversion mode" $(T2W)/run.h5 $(T2W)/fragments_times.h5 \
	  "faces mode" $(T2F)/run.h5 $(T2F)/fragments_times.h5
$(T2F)/scene.toml: ../scenes/mock_holt_test2.toml fracture_scene.py fracture.mk
	mkdir -p $(@D)
	$(PY) fracture_scene.py $< $(T2SEP_EDITS) 'fracture.mode="faces"' $(FACES_EDITS) > $@.tmp && mv $@.tmp $@
# fragfind's summary (every time) goes to fragments_times.txt beside.
work/test2-%/fragments_times.h5: work/test2-%/run.h5 $(FRAGFIND)
	$(FRAGFIND) $< --no-hulls $(foreach t,$(T2_TIMES),--time "$(t) us") -o $@ --force --quiet \
	  --threads $(THREADS) > $(@D)/fragments_times.txt
# ---- The default scene (scenes/default.toml, as the demo runs it) past its end time:
# snapshots and fragfind at DS_TIMES (us) to DS_END, the separation test at each time
# (issue 17: the demo ends once it holds). Files: default_separation.csv, .txt.
DS_END ?= 700
DS_TIMES ?= 100 200 300 $(shell seq 350 10 $(DS_END))
DSW := work/default-separation
.PHONY: validate-default-separation
validate-default-separation: $(DSW)/scene.toml
	$(call frac_run,$(DSW))
	$(FRAGFIND) $(DSW)/run.h5 --no-hulls $(foreach t,$(DS_TIMES),--time "$(t) us") -o $(DSW)/fragments_times.h5 \
	  --force --quiet --threads $(THREADS) > $(DSW)/fragments_times.txt
	$(PY) fracture_separation.py $(DSW)/fragments_times.h5 $(DSW)/run.h5 $(FRAC_DOC)/default_separation 10 \
	  $(DSW)/solver_wall.txt | tee $(FRAC_DOC)/default_separation.txt
$(DSW)/scene.toml: ../scenes/default.toml fracture.mk
	mkdir -p $(@D)
	$(PY) scene_with.py $< 'solver.end_time="$(DS_END) us"' \
	  'solver.output_times=[$(subst _, ,$(subst $(frac_space),$(frac_comma),$(foreach t,$(filter-out $(DS_END),$(DS_TIMES)),"$(t)_us")))]' \
	  > $@.tmp && mv $@.tmp $@

# ---- Test 2, both modes at 3, 2 and 1.5 mm and seeds 1-3 (issue 14): convergence with
# the mesh at the last snapshot (single-element mass, KS against the finest size, Mott mu
# above 10 grain; the paper's Fig. 9 and 10 per mode). Analyses the runs that exist (made
# by validate-test2-modes / validate-test2-faces with RES, WALL and SEED) and names the
# missing ones; it never starts a solver run.
T2C_SIZES := 3:-0.003-wall6 2: 1.5:-0.0015-wall13
T2C_RUNS = $(foreach m,conversion:weibull faces:faces,$(foreach s,$(T2C_SIZES),$(foreach k,1 2 3,\
  $(word 1,$(subst :, ,$(m))):$(word 1,$(subst :, ,$(s))):$(k):work/test2-$(word 2,$(subst :, ,$(m)))-sector$(FRAC_SECTOR)$(word 2,$(subst :, ,$(s)))$(if $(filter-out 1,$(k)),-seed$(k)))))
.PHONY: validate-test2-convergence
validate-test2-convergence: $(FRAGFIND) $(STATS)
	$(PY) fracture_convergence.py $(FRAC_DOC)/test2_convergence_sector$(FRAC_SECTOR) $(FRAGFIND) $(STATS) $(T2C_RUNS)
# The same for the faces mode with distorted casing elements eroded (mass kept), the runs
# of validate-test2-faces FACES_TAG=-erode FACES_EDITS="'fracture.distorted_solids=\"erode\"'"
# with RES and WALL given at every size (2 mm: RES=0.002 WALL=10) and SEED=2, 3; T2CE_TAG
# names another FACES_TAG's runs (the output files take it: -erode-rel ->
# test2_convergence_erode_rel_sector45).
T2CE_TAG ?= -erode
T2CE_SIZES := 3:-0.003-wall6 2:-0.002-wall10 1.5:-0.0015-wall13
T2CE_RUNS = $(foreach s,$(T2CE_SIZES),$(foreach k,1 2 3,faces_erode:$(word 1,$(subst :, ,$(s))):$(k):work/test2-faces$(T2CE_TAG)-sector$(FRAC_SECTOR)$(word 2,$(subst :, ,$(s)))$(if $(filter-out 1,$(k)),-seed$(k))))
.PHONY: validate-test2-convergence-erode
validate-test2-convergence-erode: $(FRAGFIND) $(STATS)
	$(PY) fracture_convergence.py $(FRAC_DOC)/test2_convergence$(subst -,_,$(T2CE_TAG))_sector$(FRAC_SECTOR) $(FRAGFIND) $(STATS) $(T2CE_RUNS)
