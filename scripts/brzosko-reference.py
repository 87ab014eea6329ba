#!/usr/bin/env python3
"""Run the original Brzosko et al. 2017 MATLAB code (ModelDB 233396) headless in GNU Octave.

The original's code never enters this repository: this script takes the path of a checkout of
ModelDBRepository/233396, copies its five .m files to a temporary folder, patches the main
script there at run time (plots removed; seed, ACh flag and a last trial from the command line;
optional recording of its random-generator state and trajectories) and runs `octave-cli` on it.

Two modes:

  summary   one CSV row per trial: trial, rewarded, time to the goal in force (ms, 0 = none),
            first step inside the previous goal (ms, 0 = none; trials after the move only),
            steps of the trial (ms). The original's own `time_reward*` vectors are kept too.
  record    additionally, for the trials listed with --record, binary files under OUT/ that
            spikenav's replay test reads (tests/brzosko_replay.rs, docs/brzosko2017.md):
              tK.meta      text: trial ach steps t_rew clock_start
              tK.state0    625 uint32: Octave's MT19937 state (rand("state")) at the trial's start
              tK.state1    the same after the trial's last draw
              tK.draws     the trial's first 2048 uniform draws (float64)
              tK.wstart    40×121 float64 weights at the trial's start (action-neuron major)
              tK.pos       steps × 2 float64: position after each step's move and wall push
              tK.u         (steps/10) × 40 float64: membrane potentials of steps 10, 20, …
              tK.xspk      uint32 pairs (step, place cell 1-based) of every place-cell spike
              tK.yspk      uint32 pairs (step, action neuron 1-based)
              tK.ew        per sample: float64 step, 40×121 eligibility, 40×121 weights,
                           at steps 2500, 5000, … and the trial's closing step (before dopamine)
              tK.wend      40×121 float64 weights after the end-of-trial (dopamine) update

Usage:
  scripts/brzosko-reference.py ORIG_DIR OUT --seed N --ach 0|1 [--last-trial K] [--record 1,2,21]
  scripts/brzosko-reference.py pack OUT DEST   # trim a recording into test data (tests/data/brzosko2017/)

`pack` keeps the membrane potentials of every 20th step (file u_every), the eligibility and
weight samples at multiples of 5000 steps and the closing step, and the first 512 draws; the
rest is copied as it is.
"""
import argparse, os, re, resource, shutil, subprocess, sys, tempfile, time

FILES = ["seq_neuromod_plasticity.m", "convolution.m", "convolution_type2.m", "neuron.m", "weights_update_stdp.m"]


def patch(src: str, seed: int, ach: int, last_trial: int, record: list, out: str) -> str:
    lines = src.split("\n")
    text = "\n".join(lines)
    # 1. plots: the figure set-up block and the per-trial plotting are removed.
    a = text.index("%% initialize plot open field")
    b = text.index("%% delete actions that lead out of the maze")
    text = text[:a] + text[b:]
    text = text.replace("plot_flag = 1;", "plot_flag = 0;", 1)
    text = text.replace("close all", "", 1)
    # 2. seed and ACh flag from the command line (the original never seeds).
    text = text.replace("ACh_flag=1;", f"ACh_flag={ach}; rand('state', {seed});", 1)
    # 3. the membrane potential is the neuron function's 4th output.
    text = text.replace("[Y_action_neurons,last_spike_post, Canc] = neuron(",
                        "[Y_action_neurons,last_spike_post, Canc, u_now] = neuron(", 1)
    rec_list = "[" + " ".join(str(k) for k in record) + "]"
    pre = f"""
REC_TRIALS = {rec_list}; REC_OUT = '{out}'; LAST_TRIAL = {last_trial};
rec_on = 0; old_first = 0; summary_rows = [];
"""
    text = text.replace("%% start simulation", pre + "%% start simulation", 1)
    # 4. at the trial reset (after the goal switch): start recording this trial?
    reset_hook = """
        old_first = 0; n_in_trial = 0; clock_start = i;
        rec_on = any(REC_TRIALS == tr);
        if rec_on
            st0 = rand('state'); dr = rand(1, 2048); rand('state', st0);
            rp = zeros(T_max, 2); ru = zeros(ceil(T_max/10), 40); rx = zeros(0, 2); ry = zeros(0, 2);
            rew_samples = [];
            wstart = w_tot_old;
        end
"""
    anchor = "            rew2_flag=1;\n        end\n    end"
    assert anchor in text
    text = text.replace(anchor, "            rew2_flag=1;\n        end\n" + reset_hook + "    end", 1)
    # 5. old-goal first entry (any step, the closing one included) next to the original's log.
    text = text.replace("time_reward_old(tr)=t; %store time of entrance old reward location",
                        "time_reward_old(tr)=t; if old_first == 0, old_first = n_in_trial + 1; end", 1)
    # 6. per-step recording after the wall push, before the early-termination check.
    step_hook = """
    n_in_trial = n_in_trial + 1;
    if rec_on
        rp(n_in_trial, :) = pos;
        if mod(n_in_trial, 10) == 0, ru(n_in_trial/10, :) = u_now'; end
        fx = find(X); fy = find(Y_action_neurons);
        rx = [rx; [repmat(n_in_trial, numel(fx), 1), fx(:)]];
        ry = [ry; [repmat(n_in_trial, numel(fy), 1), fy(:)]];
        if mod(n_in_trial, 2500) == 0 || t == 0
            rew_samples = [rew_samples; n_in_trial, reshape(eligibility_trace', 1, []), reshape(w_tot(1:N_action,1:N_pc)', 1, [])];
        end
    end
"""
    anchor = "    %time when trial end is 300ms after reward is found"
    assert anchor in text
    text = text.replace(anchor, step_hook + anchor, 1)
    # 7. end of trial: write the summary row and the recording; stop after LAST_TRIAL.
    end_hook = """
        if rew1_flag == 1, tg = time_reward(tr); else, tg = time_reward2(tr); end
        summary_rows = [summary_rows; tr, rew_found, tg, old_first, n_in_trial];
        if rec_on
            p = sprintf('%s/t%d', REC_OUT, tr);
            fid = fopen([p '.meta'], 'w'); fprintf(fid, '%d %d %d %d %d\\n', tr, ACh_flag, n_in_trial, t_rew, clock_start); fclose(fid);
            fid = fopen([p '.state0'], 'w'); fwrite(fid, st0, 'uint32'); fclose(fid);
            fid = fopen([p '.state1'], 'w'); fwrite(fid, rand('state'), 'uint32'); fclose(fid);
            fid = fopen([p '.draws'], 'w'); fwrite(fid, dr, 'double'); fclose(fid);
            fid = fopen([p '.wstart'], 'w'); fwrite(fid, wstart', 'double'); fclose(fid);
            fid = fopen([p '.pos'], 'w'); fwrite(fid, rp(1:n_in_trial, :)', 'double'); fclose(fid);
            fid = fopen([p '.u'], 'w'); fwrite(fid, ru(1:floor(n_in_trial/10), :)', 'double'); fclose(fid);
            fid = fopen([p '.xspk'], 'w'); fwrite(fid, rx', 'uint32'); fclose(fid);
            fid = fopen([p '.yspk'], 'w'); fwrite(fid, ry', 'uint32'); fclose(fid);
            fid = fopen([p '.ew'], 'w'); fwrite(fid, rew_samples', 'double'); fclose(fid);
            fid = fopen([p '.wend'], 'w'); fwrite(fid, w_tot(1:N_action,1:N_pc)', 'double'); fclose(fid);
        end
        if tr >= LAST_TRIAL, break; end
"""
    anchor = "        %% plot\n"
    assert anchor in text
    text = text.replace(anchor, end_hook + anchor, 1)
    text += f"""
fid = fopen('{out}/summary.csv', 'w');
fprintf(fid, 'trial,rewarded,time_to_goal_ms,old_goal_first_ms,steps,time_reward,time_reward2,time_reward_old\\n');
for k = 1:rows(summary_rows)
  fprintf(fid, '%d,%d,%d,%d,%d,%d,%d,%d\\n', summary_rows(k,:), time_reward(k), time_reward2(k), time_reward_old(k));
end
fclose(fid);
"""
    return text


def pack(src: str, dest: str):
    import glob, struct
    os.makedirs(dest, exist_ok=True)
    for meta in sorted(glob.glob(os.path.join(src, "t*.meta"))):
        stem = meta[:-5]
        name = os.path.basename(stem)
        steps = int(open(meta).read().split()[2])
        for ext in ["meta", "state0", "state1", "wstart", "pos", "xspk", "yspk", "wend"]:
            shutil.copy(f"{stem}.{ext}", os.path.join(dest, f"{name}.{ext}"))
        draws = open(f"{stem}.draws", "rb").read()
        open(os.path.join(dest, f"{name}.draws"), "wb").write(draws[: 512 * 8])
        u = open(f"{stem}.u", "rb").read()
        row = 40 * 8
        rows = [u[k * row:(k + 1) * row] for k in range(len(u) // row)]
        # rows[k] is step 10(k+1): keep steps 20, 40, ...
        open(os.path.join(dest, f"{name}.u"), "wb").write(b"".join(rows[1::2]))
        ew = open(f"{stem}.ew", "rb").read()
        rec = (1 + 2 * 40 * 121) * 8
        keep = []
        for k in range(len(ew) // rec):
            r = ew[k * rec:(k + 1) * rec]
            step = int(struct.unpack("<d", r[:8])[0])
            if step % 5000 == 0 or step == steps:
                keep.append(r)
        open(os.path.join(dest, f"{name}.ew"), "wb").write(b"".join(keep))
    open(os.path.join(dest, "u_every"), "w").write("20\n")


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "pack":
        return pack(sys.argv[2], sys.argv[3])
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("orig", help="checkout of ModelDBRepository/233396")
    ap.add_argument("out", help="output folder")
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--ach", type=int, choices=[0, 1], required=True)
    ap.add_argument("--last-trial", type=int, default=40)
    ap.add_argument("--record", default="", help="trials to record, e.g. 1,2,21")
    args = ap.parse_args()
    record = [int(k) for k in args.record.split(",") if k.strip()]
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for f in FILES:
            shutil.copy(os.path.join(args.orig, f), tmp)
        main_m = os.path.join(tmp, FILES[0])
        src = open(main_m).read()
        open(main_m, "w").write(patch(src, args.seed, args.ach, args.last_trial, record, out))
        t0 = time.time()
        r = subprocess.run(["octave-cli", "--norc", "--no-gui", "-q", "--eval", "seq_neuromod_plasticity"], cwd=tmp)
        ru = resource.getrusage(resource.RUSAGE_CHILDREN)
        # Octave's CPU (user + system) and wall time, for the speed comparison.
        with open(os.path.join(out, "cpu.txt"), "w") as f:
            f.write(f"{ru.ru_utime + ru.ru_stime:.2f} {time.time() - t0:.2f}\n")
        sys.exit(r.returncode)


if __name__ == "__main__":
    main()
