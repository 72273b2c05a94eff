#!/bin/sh
# The distributed solver against one process (issue #18), one ctest per case:
#   check_mpi_run.sh setup   DIR MESHER SOLVER SCENE [PYTHON SCENE_WITH EDIT...]
#                                                           mesh and the one-process run (a fixture);
#                                                           with edits, of DIR/scene.toml, the scene
#                                                           with them (pipelines/scene_with.py)
#   check_mpi_run.sh ranks N DIR SOLVER SCENE MPIEXEC PYTHON COMPARE
#                                                           mpirun -np N: the run file equals the
#                                                           one-process one, every dataset (compare_runs.py)
#   check_mpi_run.sh refuse DIR SOLVER SCENE MPIEXEC       a scene with cracks along faces is refused
#                                                           under mpirun, naming the key (exit code 3)
#   check_mpi_run.sh restart N M DIR SOLVER SCENE MPIEXEC PYTHON COMPARE STOP
#                                                           a run on N ranks (1: one process) stopped
#                                                           at STOP (--stop-at) leaves a checkpoint equal
#                                                           to one process's, dataset by dataset; resumed
#                                                           on M ranks (--restart), the run file equals
#                                                           the one-process run never stopped
#   check_mpi_run.sh damaged DIR PYTHON                     the one-process run of DIR has damage to
#                                                           compare: above 1 in some casing element,
#                                                           above 0 in most, a factor per element
# mpirun runs as root and with more ranks than cores here (CI: root on 2 cores):
# OMPI_ALLOW_RUN_AS_ROOT, OMPI_ALLOW_RUN_AS_ROOT_CONFIRM and
# OMPI_MCA_rmaps_base_oversubscribe are set by the test's environment.
set -u
case "$1" in
  setup)
    dir=$2 mesher=$3 solver=$4 scene=$5
    mkdir -p "$dir" || exit 1
    if [ $# -gt 5 ]; then
      python=$6 scene_with=$7
      shift 7
      "$python" "$scene_with" "$scene" "$@" > "$dir/scene.toml" || exit 1
      scene=$dir/scene.toml
    fi
    "$mesher" "$scene" -o "$dir/mesh.h5" --force --quiet &&
      "$solver" "$dir/mesh.h5" --scene "$scene" -o "$dir/serial.h5" --force --quiet --threads 2
    ;;
  ranks)
    n=$2 dir=$3 solver=$4 scene=$5 mpiexec=$6 python=$7 compare=$8
    "$mpiexec" -n "$n" "$solver" "$dir/mesh.h5" --scene "$scene" -o "$dir/mpi$n.h5" --force --quiet --threads 1 &&
      "$python" "$compare" "$dir/serial.h5" "$dir/mpi$n.h5"
    ;;
  refuse)
    dir=$2 solver=$3 scene=$4 mpiexec=$5
    sed 's/^enabled = false/enabled = true\nmode = "faces"/' "$scene" > "$dir/faces.toml"
    "$mpiexec" -n 2 "$solver" "$dir/mesh.h5" --scene "$dir/faces.toml" -o "$dir/refused.h5" --force --quiet \
      2> "$dir/refused.err"
    rc=$?
    cat "$dir/refused.err"
    test $rc -eq 3 && grep -q '\[fracture\], key mode' "$dir/refused.err" && test ! -e "$dir/refused.h5"
    ;;
  restart)
    n=$2 m=$3 dir=$4 solver=$5 scene=$6 mpiexec=$7 python=$8 compare=$9 stop=${10}
    on() {  # on K ARGS...: the solver on K ranks, one process for K = 1
      k=$1
      shift
      if [ "$k" -eq 1 ]; then "$solver" "$@"; else "$mpiexec" -n "$k" "$solver" "$@"; fi
    }
    out="$dir/restart_${n}_to_$m.h5" one="$dir/stopped_${n}_to_$m.h5"
    rm -f "$out"  # a stopped run writes none
    on "$n" "$dir/mesh.h5" --scene "$scene" -o "$out" --force --quiet --threads 1 --stop-at "$stop" &&
      test -f "$out.work/checkpoint.h5" && test ! -e "$out" || exit 1
    if [ "$n" -ne 1 ]; then
      "$solver" "$dir/mesh.h5" --scene "$scene" -o "$one" --force --quiet --threads 1 --stop-at "$stop" &&
        "$python" "$compare" "$one.work/checkpoint.h5" "$out.work/checkpoint.h5" || exit 1
    fi
    on "$m" "$dir/mesh.h5" --scene "$scene" -o "$out" --quiet --threads 1 --restart &&
      "$python" "$compare" "$dir/serial.h5" "$out"
    ;;
  damaged)
    dir=$2 python=$3
    "$python" - "$dir/serial.h5" <<'EOF'
import sys
import h5py
import numpy as np
with h5py.File(sys.argv[1], "r") as f:
    s = f["snapshots"][sorted(f["snapshots"].keys())[-1]]
    casing = f["mesh/elements/material"][()] == 0
    d = s["elements/damage"][()][casing]
    factors = np.unique(s["elements/fracture_factor"][()][casing]).size
print(f"casing: {casing.sum()} elements, damage max {d.max():.3f}, {int((d > 0).sum())} damaged, {factors} distinct factors")
sys.exit(0 if d.max() > 1 and (d > 0).mean() > 0.5 and factors == casing.sum() else 1)
EOF
    ;;
  *)
    echo "usage: check_mpi_run.sh setup|ranks|refuse|restart|damaged ..." >&2
    exit 2
    ;;
esac
