#!/usr/bin/env bash
# The GPU figures of BENCHMARKS.md and docs/VALIDATION.md, on one device:
#   tools/device_figures.sh BINARY OUT PART [DEVICE]
# PART `speed`: sph devices; sph bench of the dam break at 16k/130k/1M fluid
#   particles and of SPHERIC test 2 at 0.01 and 0.006 m (h = 1.3 dp and, as
#   DualSPHysics, 2 dp), each search; the 2D dam break's per-step overhead.
# PART `scaling`: the scaling chart from 1e4 to 1e7 particles, both searches.
# PART `render`: sph bench --render, whole frames headless at 130k and 1M
#   fluid particles (the GPU's EGL must be set up, see the device README).
# PART `studies`: both studies, the peer on the machine's CPUs (a binary built
#   with `--features salva`; their wall time is in the logs).
# PART `validate`: sph validate all.
# PART `convergence`: sph validate convergence (every case over its ladder).
# PART `dfsph`: wall seconds per simulated second of the 3D dam break at 1M
#   fluid particles (0.5 s), weakly compressible and DFSPH; the 2D dam break
#   of both (and the thesis model) at a/dp 25, 50 and 100 to T = 6 with
#   their front errors; the DFSPH bench with its iterations per step.
# PART `bodies`: the cost of moving boundary particles each step (the
#   `bodies` column of sph bench) on the wave maker at about 1M particles.
# PART `dfsph-front`: the 2D DFSPH dam break at a/dp 100, fresh and in the
#   validation's sequence (its front, issue 18).
# PART `dfsph-numerics`: the same to T = 1 built three ways (SPH_CL_OPTIONS):
#   as is, -cl-opt-disable, correctly rounded division and sqrt.
# PART `dfsph-onset`: the 3D DFSPH dam break at four spacings down to 1M
#   fluid particles, and at 1M with a tighter tolerance, more iterations or a
#   smaller CFL number (issue 18: where it goes unstable).
# PART `spheric-onset`: SPHERIC test 2 at 0.02 m to t = 1 s (UNTIL), the scene and
#   one-factor variants, and older binaries (BISECT) on their own scenes.
# PART `spheric-finest`: SPHERIC test 2 at 0.006 m to t = 1.4 s with its probes.
# PART `moving`: sph validate sloshing and wave-maker, piston and flap (the moving tank, the
#   paddle and its sponge layer) at their full plans.
# PART `flume-flap`: the flap at h/dp 20 and 40 with the flume's physics of
#   2026-12-25 (no viscosity, c0 = 30 m/s).
# PART `ranks`: mpirun over 1, 2, 4 and 8 GPUs (strong and weak scaling;
#   a binary built with `--features mpi`, Open MPI on the machine).
# PART `baseline`: the bench commands an older binary (before `--searches`)
#   understands, to compare within one lease, on that binary's scene files
#   (SCENES).
# SCENES (default data/scenes) is the folder `speed`, `render` and `baseline`
#   take their scene files from: an older binary's own, to time it in the same lease.
# STEP_LIMIT (seconds), if set, bounds each command (see `step`).
# DEVICE is a substring of the OpenCL device label (default: nvidia).
# Each command's output goes to OUT/NAME.log; charts and CSVs into OUT/.
# Chart text needs a TTF font: on a machine without fonts, set SPH_FONT to
# one (e.g. a copied DejaVuSans.ttf), or the charts come without text.
set -uo pipefail
bin=$1 out=$2 part=$3 device=${4:-nvidia}
mkdir -p "$out"
# With STEP_LIMIT (seconds) each command is interrupted (SIGINT, as Ctrl-C)
# when it runs longer, so that a call's time limit does not cut the
# script off and the next step runs: `run` stops cleanly with its frames,
# `validate` keeps the runs it finished; `bench` and `study`, which write
# their tables at the end, lose theirs.
step() {
    local name=$1
    shift
    echo "==> $name: $*"
    local started=$SECONDS guard=()
    [ -n "${STEP_LIMIT:-}" ] && guard=(timeout -s INT -k 20 "$STEP_LIMIT")
    ${guard[@]+"${guard[@]}"} "$bin" "$@" 2>&1 | tee "$out/$name.log" | grep -v -E '^\s*$|\[' | tail -40
    echo "    ($((SECONDS - started)) s)"
}
scenes=${SCENES:-data/scenes}
spheric=(--scene "$scenes/spheric_test2.ron" --sizes 675400,3126000 --steps 20 --warmup 5)
case $part in
speed)
    step devices devices
    step bench bench --device "$device" --scene "$scenes/dam_break_3d.ron" --searches cell-list,cell-list-fused,cell-list-half,cell-list-fused-half,octant-map,cell-list-morton --csv "$out/bench.csv"
    step bench_2d bench --device "$device" --scene "$scenes/dam_break_2d.ron" --sizes 1250 --steps 2000 --warmup 100 \
        --searches cell-list,cell-list-fused,cell-list-fused-half,octant-map
    step bench_spheric bench --device "$device" "${spheric[@]}" --searches cell-list,cell-list-fused,cell-list-half,cell-list-fused-half,octant-map \
        --csv "$out/bench_spheric.csv"
    step bench_spheric_h2 bench --device "$device" "${spheric[@]}" --smoothing 2.0 --searches cell-list,cell-list-fused,cell-list-half,cell-list-fused-half,octant-map \
        --csv "$out/bench_spheric_h2.csv"
    ;;
scaling)
    step scaling bench --device "$device" --sizes 10000,30000,100000,300000,1000000,3000000,10000000 --steps 10 \
        --searches cell-list,octant-map --csv "$out/scaling.csv" --chart "$out/scaling.png"
    ;;
render)
    # headless EGL on the GPU (see the device tool's README: the glvnd loaders unpacked first)
    step render bench --device "$device" --render --scene "$scenes/dam_break_3d.ron" --sizes 130000,1000000 --frames 30 --warmup 5 \
        --searches cell-list,cell-list-fused,cell-list-fused-half
    ;;
studies)
    step speed_accuracy study speed-accuracy --device "$device" --resolutions 25,50,100 --peer --out "$out/speed_accuracy"
    step stability study stability --device "$device" --out "$out/stability"
    ;;
validate)
    step validate validate all --device "$device" --out "$out/validate"
    ;;
convergence)
    step convergence validate convergence --device "$device" --out "$out/validate"
    ;;
dfsph)
    # (the runs' frames of 1M particles stay out of OUT, too large to come
    # back from the device; their summaries are copied in)
    for scene in dam_break_3d dam_break_3d_dfsph; do
        step "run_$scene" run "data/scenes/$scene.ron" --device "$device" --spacing 0.0063 --until 0.5 \
            --overwrite --out "/tmp/dfsph_$scene"
        cp "/tmp/dfsph_$scene/summary.json" "$out/${scene}_summary.json"
    done
    step validate_dam_break validate dam-break --device "$device" --out "$out/validate_dfsph"
    step bench_dfsph bench --device "$device" --scene data/scenes/dam_break_3d_dfsph.ron --sizes 130000,1000000 \
        --steps 20 --warmup 5 --searches cell-list,octant-map --csv "$out/bench_dfsph.csv"
    ;;
dfsph-front)
    # The 2D DFSPH dam break at a/dp 100 (issue 18: its front is 36-49% off on
    # the H100 and 16% on PoCL): a fresh run to T = 6 with its front probe,
    # then the validation's run of the same rung after the other models'.
    step dfsph_front_fresh run data/scenes/dam_break_2d_dfsph.ron --device "$device" --spacing 0.005 --until 0.96 \
        --overwrite --out "$out/dfsph_front_fresh"
    step dfsph_front_validate validate dam-break --device "$device" --resolutions 100 --out "$out/validate_100"
    ;;
dfsph-numerics)
    # The 2D DFSPH dam break at a/dp 100 to T = 1 (t = 0.16 s), frames every
    # 0.04 s, as the device's compiler builds it and without its
    # optimisations or with correctly rounded division and sqrt (issue 18:
    # its front leads PoCL's by 0.26 a at T = 0.5, fresh or not).
    i=0
    for o in "" -cl-opt-disable -cl-fp32-correctly-rounded-divide-sqrt; do
        i=$((i + 1))
        echo "    SPH_CL_OPTIONS=$o"
        SPH_CL_OPTIONS="$o" step "dfsph_numerics_$i" run data/scenes/dam_break_2d_dfsph.ron --device "$device" \
            --spacing 0.005 --until 0.16 --every 0.04 --overwrite --out "$out/dfsph_numerics_$i"
    done
    ;;
dfsph-onset)
    # Where the 3D DFSPH dam break stops being stable as the spacing falls,
    # and whether a tighter tolerance, more iterations or a smaller step
    # moves it (scene variants written beside OUT).
    scene=data/scenes/dam_break_3d_dfsph.ron
    for s in 0.01 0.0085 0.0075 0.0063; do
        step "onset_$s" run $scene --device "$device" --spacing $s --steps 80 --overwrite --out "$out/onset_$s"
    done
    sed 's/density_tolerance: 0.001/density_tolerance: 0.0001/' $scene > "$out/tight.ron"
    sed 's/max_iterations: [0-9]*)/max_iterations: 10000)/' $scene > "$out/iterations.ron"
    for v in tight iterations; do
        step "onset_$v" run "$out/$v.ron" --device "$device" --spacing 0.0063 --steps 80 --overwrite --out "$out/onset_$v"
    done
    step onset_cfl run $scene --device "$device" --spacing 0.0063 --cfl 0.05 --steps 160 --overwrite --out "$out/onset_cfl"
    ;;
spheric-onset)
    # SPHERIC test 2 at dp 0.02 m to t = 1 s (issue 15: it went unstable at
    # 0.772 s): the scene and one-factor variants of it (written beside OUT),
    # then each older binary in BISECT (a folder of COMMIT/sph with that
    # commit's COMMIT/spheric_test2.ron) on its own scene.
    scene=data/scenes/spheric_test2.ron
    onset() {
        local name=$1 b=$2 sc=$3
        shift 3
        echo "==> $name: $b run $sc $*"
        local started=$SECONDS
        "$b" run "$sc" --device "$device" --spacing 0.02 --until "${UNTIL:-1.0}" --out "$out/$name" "$@" \
            > "$out/$name.log" 2>&1
        echo "    ($((SECONDS - started)) s) $(grep -v '^progress' "$out/$name.log" | tail -3 | tr '\n' ' ')"
    }
    sed 's/diffusion: 0.1/diffusion: 0.0/' $scene > "$out/no_diffusion.ron"
    sed 's/alpha: 0.02/alpha: 0.05/' $scene > "$out/alpha.ron"
    sed 's/Spacings(1.3)/Spacings(1.5)/' $scene > "$out/h15.ron"
    onset spheric_base "$bin" $scene
    onset spheric_cfl "$bin" $scene --cfl 0.1
    for v in no_diffusion alpha h15; do
        onset "spheric_$v" "$bin" "$out/$v.ron"
    done
    for d in ${BISECT:+$BISECT/*/}; do
        onset "bisect_$(basename "$d")" "$d/sph" "$d/spheric_test2.ron"
    done
    ;;
spheric-finest)
    # SPHERIC test 2 at dp 0.006 m (3.1M fluid particles) through the impact
    # and the first run-up (t = 1.4 s, about 5 min on an H100; 6 s does not
    # fit a 10-minute call): the convergence ladder's quantities (P1's
    # arrival, P1 and P3 over 0.6-1.4 s) from probes.csv.
    step spheric_0.006 run data/scenes/spheric_test2.ron --device "$device" --spacing 0.006 --until 1.4 \
        --overwrite --out "$out/spheric_0.006"
    ;;
moving)
    step validate_sloshing validate sloshing --device "$device" --out "$out/validate"
    step validate_wave_maker validate wave-maker --device "$device" --out "$out/validate"
    step validate_wave_maker_flap validate wave-maker --paddle flap --device "$device" --out "$out/validate"
    ;;
flume-flap)
    # The flap's two finer rungs of `moving` alone (that call ran out of
    # time in them), with the flume's physics of 2026-12-25 (no viscosity,
    # c0 = 30 m/s; h/dp 40 with the old physics: VALIDATION 9.4).
    step validate_wave_maker_flap_finer validate wave-maker --paddle flap --resolutions 20,40 \
        --device "$device" --out "$out/validate"
    ;;
bodies)
    step bench_bodies bench --device "$device" --scene data/scenes/wave_maker_2d.ron --sizes 100000,1000000 \
        --steps 20 --warmup 5 --searches cell-list --csv "$out/bench_bodies.csv"
    ;;
baseline)
    step base_bench bench --device "$device" --scene "$scenes/dam_break_3d.ron"
    step base_bench_spheric bench --device "$device" "${spheric[@]}"
    step base_bench_spheric_h2 bench --device "$device" "${spheric[@]}" --smoothing 2.0 --neighbours 320
    step base_run_2d run "$scenes/dam_break_2d.ron" --headless --device "$device" --steps 3000 --out /tmp/base_2d
    ;;
ranks)
    # A binary built with --features mpi, and mpirun on the machine (Open MPI's
    # runtime debs unpacked as the .gl ones are). Strong scaling: SPHERIC test 2
    # at dp 0.006 m (4.4M particles) on 1, 2, 4 and 8 GPUs; weak scaling: the 3D
    # dam break at about 4M fluid particles per GPU. Each summary.json has the
    # ranks' particles, ghosts and exchange ms per step.
    gpus=$(nvidia-smi -L 2>/dev/null | wc -l)
    ranks_run() {
        local name=$1 n=$2
        shift 2
        echo "==> $name: mpirun -n $n $*"
        local started=$SECONDS
        mpirun --allow-run-as-root -n "$n" "$bin" run "$@" --device "$device" -q --out "$out/$name" --overwrite \
            > "$out/$name.log" 2>&1
        echo "    ($((SECONDS - started)) s) $(grep -o '"wall_seconds": [0-9.]*' "$out/$name/summary.json" 2>/dev/null)"
    }
    for n in 1 2 4 8; do
        [ "$n" -le "$gpus" ] || break
        ranks_run "ranks_strong_$n" "$n" data/scenes/spheric_test2.ron --spacing 0.006 --steps 200
        # about 4M fluid particles per rank (the 3D dam break has 16k at 0.02 m: 4M at 0.00317 m)
        weak=$(python3 -c "print(round(0.00317 / $n ** (1 / 3), 6))")
        ranks_run "ranks_weak_$n" "$n" data/scenes/dam_break_3d.ron --spacing "$weak" --steps 200
    done
    ;;
*)
    echo "PART must be speed, scaling, render, studies, validate, convergence, dfsph, dfsph-front, dfsph-numerics, dfsph-onset, spheric-onset, spheric-finest, bodies, moving, flume-flap, ranks or baseline" >&2
    exit 1
    ;;
esac
