"""deploy.cortex_m4: the generated controller on an emulated Cortex-M4F (QEMU mps2-an386).

Builds tests/deploy/paper_loop.c around a generated controller for the host and for the
Cortex-M4F, runs both (the M4 under qemu-system-arm with -icount shift=0, so that its virtual
clock counts instructions), and checks:
  - the M4's closed-loop trajectory against the host's (same C, different compiler and libm);
  - the M4's replay of NAME_vectors.h against the library's outputs, status bits exactly;
  - instructions per controller step (SysTick around the steps, calibrated on a loop of known
    length; the mean against 1,500, the slowest against its measured bound), flash and RAM of a
    controller-only link,
    against issue 16's targets;
  - SysTick's count of the slowest step against QEMU's trace of every instruction, which also
    says where they go (the kernel, libm, libgcc's soft double).
Exit 0 pass, 1 fail, 2 bad arguments, 77 skipped (a cross tool, newlib or QEMU absent).

  deploy_test.py --work DIR (--gen DIR | --cli DHOSMC --design DESIGN.json) [--name NAME]
"""
import argparse
import math
import os
import re
import shutil
import struct
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SKIP = 77
M4_FLAGS = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard", "-O2"]
C_FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
QEMU = ["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none", "-serial",
        "none", "-icount", "shift=0"]
# Issue 16's targets (n = 3, float): instructions per step (the mean and every step), controller
# flash, RAM per window sample. Measured: mean 1,041, the slowest 1,466 (sample 1249: 6
# evaluations of the norm, ~125 instructions each, where V falls by 10 between samples of this
# noisy loop; docs/deploy.md), flash 7,768 B.
MAX_INSTRUCTIONS = 1500
WORST_INSTRUCTIONS = 1500
MAX_FLASH = 8192
# The controller's stack (n = 3, float): measured 276 B (the step 272, reset 4), was 252 B.
MAX_STACK = 320
RAM_BASE, RAM_PER_SAMPLE = 256, 4
# Tolerances, relative to the largest |value| of the host's run. The M4 runs the same C99 with
# the same IEEE float and double operations (no contraction under -std=c99), and the float
# controller calls no libm function on its normal path (M^χ of eq. (Psi) is the kernel's own):
# the controller is bit for bit the host's; only the plant's sin/cos (double, newlib against
# glibc) differ, by an ulp now and then. Measured: trajectory 8.8e-18 (x3) relative, u equal.
TRAJECTORY_RTOL = 1e-4
REPLAY_RTOL = 1e-5  # about 80 float ulp of max |u|


def fail(msg):
    print("deploy.cortex_m4: FAIL: " + msg)
    return 1


def run(cmd, what, timeout=120, **kw):
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                           stdin=subprocess.DEVNULL, **kw)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"{what} timed out after {timeout} s: {' '.join(cmd)}")
    if r.returncode != 0:
        raise RuntimeError(f"{what} failed (exit {r.returncode}): {' '.join(cmd)}\n"
                           f"{r.stdout[-2000:]}{r.stderr[-2000:]}")
    return r.stdout


def missing_tools():
    """The Debian packages whose tools are absent (scripts/setup.sh test installs them)."""
    missing = []
    for prog, pkg in (("gcc", "gcc"), ("arm-none-eabi-gcc", "gcc-arm-none-eabi"),
                      ("arm-none-eabi-size", "binutils-arm-none-eabi"),
                      ("qemu-system-arm", "qemu-system-arm")):
        if shutil.which(prog) is None:
            missing.append(f"{prog} ({pkg})")
    if shutil.which("arm-none-eabi-gcc"):
        r = subprocess.run(["arm-none-eabi-gcc", *M4_FLAGS, "-print-file-name=libc_nano.a"],
                           capture_output=True, text=True)
        if not os.path.isabs(r.stdout.strip()):
            missing.append("newlib's libc_nano.a (libnewlib-arm-none-eabi)")
    return missing


def hex_double(h):
    return struct.unpack(">d", bytes.fromhex(h))[0]


def parse(text, where):
    out = {"x": [], "slow": []}
    for line in text.splitlines():
        f = line.split()
        if not f:
            continue
        if f[0] == "begin":
            out["order"], out["window"], out["real_bytes"], out["state_bytes"] = map(int, f[1:5])
        elif f[0] == "x":
            out["x"].append((int(f[1]), [hex_double(v) for v in f[2:-1]], int(f[-1])))
        elif f[0] == "replay":
            out["replay"] = dict(n=int(f[1]), max_du=hex_double(f[2]), max_u=hex_double(f[3]),
                                 mismatches=int(f[4]), first=int(f[5]), nonfinite=int(f[6]),
                                 max_dt=hex_double(f[7]))
        elif f[0] == "loop_vs_vectors":
            out["max_dy"] = hex_double(f[1])
        elif f[0] == "calibration":
            out["calibration"] = (int(f[1]), int(f[2]))
        elif f[0] == "mean":
            out["mean"] = tuple(map(int, f[1:4]))
        elif f[0] == "slow":
            out["slow"].append(tuple(map(int, f[1:6])))
        elif f[0] == "end":
            out["end"] = True
    if "end" not in out or "replay" not in out:
        raise RuntimeError(f"{where} stopped early:\n{text[-2000:]}")
    return out


def map_objects(path):
    """(archive member or object) -> bytes, over the allocated input sections of a map file."""
    text = open(path).read()
    text = text[text.index("Linker script and memory map"):]
    sizes = {}
    section = r"^ (\.(?:text|rodata|data|bss)\S*)\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)$"
    for m in re.finditer(section, text, re.M):
        size = int(m.group(3), 16)
        if size:
            origin = os.path.basename(m.group(4))
            sizes[origin] = sizes.get(origin, 0) + size
    return sizes


SOFT_DOUBLE = re.compile(r"^__(aeabi_[cdl]|\w*df\d|fix\w*df\w*|float\w*df|truncdfsf2|extendsfdf2)")


def profile(elf, step_fn, work):
    """Instructions per step by function, from QEMU's trace of every instruction (one per
    translation block, -d exec): a step is what runs from main's call of step_fn to the return.
    Returns the per-step totals and the per-function counts of each step."""
    log = os.path.join(work, "trace.fifo")
    if os.path.exists(log):
        os.remove(log)
    os.mkfifo(log)
    one = ["-accel", "tcg,one-insn-per-tb=on"]  # QEMU >= 8.1; older ones spell it -singlestep
    probe = subprocess.run(["qemu-system-arm", "-M", "mps2-an386", "-accel", "tcg,help"],
                           capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if "one-insn-per-tb" not in probe.stdout + probe.stderr:
        one = ["-singlestep"]
    console = os.path.join(work, "profile_m4.out")
    qemu = subprocess.Popen([*QEMU, *one, "-d", "exec,nochain", "-D", log, "-chardev",
                             f"file,id=semihost,path={console}", "-semihosting-config",
                             "enable=on,target=native,chardev=semihost", "-kernel", elf],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    steps, prev, inside = [], "", False
    with open(log) as trace:
        for line in trace:
            f = line.rsplit(None, 1)
            name = f[-1] if f and not f[-1].endswith("]") else "?"
            if name == step_fn and prev == "main":
                steps.append({})
                inside = True
            elif name == "main":
                inside = False
            if inside:
                steps[-1][name] = steps[-1].get(name, 0) + 1
            prev = name
    err = qemu.communicate(timeout=120)[1]
    os.remove(log)
    if qemu.returncode != 0:
        raise RuntimeError(f"QEMU's trace run failed (exit {qemu.returncode}): {err[-1000:]}")
    return steps


def grouped(counts):
    """Function counts with libgcc's soft double functions summed into one."""
    g = {}
    for name, c in counts.items():
        key = "soft double (libgcc)" if SOFT_DOUBLE.match(name) else name
        g[key] = g.get(key, 0) + c
    return sorted(g.items(), key=lambda kv: -kv[1])


def size_of(elf):
    out = run(["arm-none-eabi-size", "-A", elf], "arm-none-eabi-size")
    sec = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) >= 2 and f[0].startswith(".") and f[1].isdigit():
            sec[f[0]] = int(f[1])
    flash = sec.get(".text", 0) + sec.get(".ARM.exidx", 0) + sec.get(".data", 0)
    ram = sec.get(".data", 0) + sec.get(".bss", 0)
    return flash, ram


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--work", required=True, help="build folder (created)")
    ap.add_argument("--gen", help="a folder written by dhosmc codegen")
    ap.add_argument("--cli", help="the dhosmc program: runs codegen on --design into WORK/gen")
    ap.add_argument("--design", help="the design file for --cli")
    ap.add_argument("--name", default="dhosmc_ctrl", help="the controller's NAME (codegen --name)")
    a = ap.parse_args()
    if (a.gen is None) == (a.cli is None) or (a.cli and not a.design):
        print("deploy_test: give --gen DIR, or --cli DHOSMC with --design FILE", file=sys.stderr)
        return 2
    if not re.fullmatch(r"[A-Za-z_]\w*", a.name):
        print(f"deploy_test: --name must be a C identifier, got '{a.name}'", file=sys.stderr)
        return 2
    missing = missing_tools()
    if missing:
        print("deploy.cortex_m4: SKIPPED: missing " + ", ".join(missing) +
              "; install them with scripts/setup.sh test")
        return SKIP
    work = os.path.abspath(a.work)
    os.makedirs(work, exist_ok=True)
    name = a.name
    gen = a.gen
    try:
        if a.cli:
            gen = os.path.join(work, "gen")
            shutil.rmtree(gen, ignore_errors=True)
            run([a.cli, "codegen", a.design, "--controller", "delayed-hosmc", "--chi", "1.1",
                 "--eta", "0.1", "--step", "5e-3", "--scalar", "float", "--name", name,
                 "--out", gen], "dhosmc codegen")
        gen = os.path.abspath(gen)
        for f in (f"{name}.h", f"{name}.c", f"{name}_vectors.h"):
            if not os.path.isfile(os.path.join(gen, f)):
                return fail(f"{gen} has no {f} (generated by dhosmc codegen --name {name})")
        ctrl_c = os.path.join(gen, f"{name}.c")
        inc = ["-I", gen, "-I", HERE, f"-DCTRL={name}"]
        loop = [os.path.join(HERE, "paper_loop.c")]

        # The host.
        host_exe = os.path.join(work, "paper_loop_host")
        run(["gcc", *C_FLAGS, "-O2", *inc, *loop, os.path.join(HERE, "host_platform.c"), ctrl_c,
             "-lm", "-o", host_exe], "the host build")
        host = parse(run([host_exe], "the host run"), "the host run")

        # The Cortex-M4F.
        m4 = os.path.join(HERE, "m4")
        link = ["-nostartfiles", "-T", os.path.join(m4, "m4.ld"), "--specs=nano.specs",
                "-Wl,--gc-sections"]
        cross = ["arm-none-eabi-gcc", *M4_FLAGS, *C_FLAGS, "-ffunction-sections",
                 "-fdata-sections", "-I", m4]
        def objects(sources, flags, tag):
            """Compiled one by one, so that the map file names each object."""
            objs = []
            os.makedirs(os.path.join(work, tag), exist_ok=True)
            for src in sources:
                obj = os.path.join(work, tag, os.path.splitext(os.path.basename(src))[0] + ".o")
                run([*cross, *inc, *flags, "-c", src, "-o", obj], f"compiling {src} for the M4")
                objs.append(obj)
            return objs

        m4_elf = os.path.join(work, "paper_loop_m4.elf")
        objs = objects([*loop, os.path.join(m4, "platform.c"), os.path.join(m4, "startup.c"),
                        ctrl_c], [], "loop")
        run([*cross, *objs, *link, "-Wl,-Map=" + m4_elf + ".map", "-lm", "-o", m4_elf],
            "the M4 link")
        # Semihosting output into a file (QEMU's default console is its stderr, mixed with its
        # own messages).
        console = os.path.join(work, "paper_loop_m4.out")
        if os.path.exists(console):
            os.remove(console)
        run([*QEMU, "-chardev", f"file,id=semihost,path={console}", "-semihosting-config",
             "enable=on,target=native,chardev=semihost", "-kernel", m4_elf], "QEMU", timeout=90)
        target = parse(open(console).read(), "the M4 run")

        # Controller-only links: with and without the controller.
        links = {}
        for variant, extra in (("controller", ["-fstack-usage"]),
                               ("baseline", ["-DDEPLOY_BASELINE"])):
            elf = os.path.join(work, f"{variant}_only_m4.elf")
            srcs = [os.path.join(HERE, "controller_only.c"), os.path.join(m4, "platform.c"),
                    os.path.join(m4, "startup.c")] + ([ctrl_c] if variant == "controller" else [])
            objs = objects(srcs, extra, variant)
            run([*cross, *objs, *link, "-Wl,-Map=" + elf + ".map", "-lm", "-o", elf],
                f"the {variant}-only M4 link")
            links[variant] = (size_of(elf), map_objects(elf + ".map"))
        # Where the instructions go: the first steps up to the slowest one, traced.
        cal_instr, cal_ticks = target["calibration"]
        per_tick = cal_instr / cal_ticks
        worst = max(((b - a) * per_tick / r, k) for k, r, b, a, _ in target["slow"])
        traced = max(200, worst[1] + 1)
        prof_elf = os.path.join(work, "profile_m4.elf")
        objs = objects([*loop, os.path.join(m4, "platform.c"), os.path.join(m4, "startup.c"),
                        ctrl_c], [f"-DDEPLOY_PROFILE_STEPS={traced}"], "profile")
        run([*cross, *objs, *link, "-lm", "-o", prof_elf], "the M4 profile link")
        steps = profile(prof_elf, f"{name}_step", work)
        if len(steps) != min(traced, len(host["x"])):
            raise RuntimeError(f"the trace shows {len(steps)} steps, not {traced}")
    except (RuntimeError, OSError, subprocess.TimeoutExpired) as e:
        return fail(str(e))

    problems = []  # each printed at the end; any one fails the test
    n = host["order"]
    print(f"deploy.cortex_m4: controller {name} from {gen}: n = {n}, window {host['window']} "
          f"samples, {'float' if host['real_bytes'] == 4 else 'double'}")

    # 1. Trajectories.
    if len(host["x"]) != len(target["x"]) or not host["x"]:
        problems.append(f"the host printed {len(host['x'])} samples, the M4 {len(target['x'])}")
    else:
        cols = n + 1  # x_1..x_n, u
        dmax = [0.0] * cols
        vmax = [0.0] * cols
        first_diff = None
        for (k, hv, hs), (k2, tv, ts) in zip(host["x"], target["x"]):
            for i in range(cols):
                d = abs(hv[1 + i] - tv[1 + i])
                if not d <= dmax[i]:
                    dmax[i] = d if d == d else math.inf
                vmax[i] = max(vmax[i], abs(hv[1 + i]))
            if first_diff is None and (hv != tv or hs != ts):
                first_diff = k
        labels = [f"x{i + 1}" for i in range(n)] + ["u"]
        print(f"  trajectory, M4 vs host, {len(host['x'])} samples (plant in double, controller "
              f"in its scalar): " + ", ".join(
                  f"max|d{l}| = {d:.3g} ({d / v if v else 0:.3g} rel.)"
                  for l, d, v in zip(labels, dmax, vmax)) +
              ("; bit-identical" if first_diff is None
               else f"; first difference at k = {first_diff}"))
        for l, d, v in zip(labels, dmax, vmax):
            if not d <= TRAJECTORY_RTOL * v:
                problems.append(f"the M4 trajectory's {l} differs from the host's by {d:.3g} "
                                f"> {TRAJECTORY_RTOL:g} * max|{l}| = {TRAJECTORY_RTOL * v:.3g}")

    # Informational: the C loop reproduces the library's loop (its y) up to the plant's libm.
    print(f"  the C loop's y against the vectors' y (the library's loop): max|dy| = "
          f"{host['max_dy']:.3g} on the host, {target['max_dy']:.3g} on the M4")

    # 2. Replays.
    for who, r in (("host", host["replay"]), ("M4", target["replay"])):
        rel = r["max_du"] / r["max_u"] if r["max_u"] else r["max_du"]
        print(f"  replay of {name}_vectors.h on the {who}: {r['n']} samples, max|du| = "
              f"{r['max_du']:.3g} ({rel:.3g} of max|u| = {r['max_u']:.4g}), status mismatches "
              f"{r['mismatches']}, non-finite u {r['nonfinite']}")
        if not rel <= REPLAY_RTOL:
            problems.append(f"the {who}'s replay: max|du| = {r['max_du']:.3g} > "
                            f"{REPLAY_RTOL:g} * max|u|")
        if r["mismatches"] or r["nonfinite"]:
            problems.append(f"the {who}'s replay: {r['mismatches']} status mismatches (first at "
                            f"k = {r['first']}), {r['nonfinite']} non-finite u")
        if r["max_dt"] > 1e-12:
            problems.append(f"the vectors' time stamps are not k*5e-3 (off by "
                            f"{r['max_dt']:.3g} s)")

    # 3. Instructions per step.
    n_steps, t_step, t_empty = target["mean"]
    mean = (t_step - t_empty) * per_tick / n_steps
    print(f"  calibration: {cal_instr} instructions = {cal_ticks} SysTick ticks, "
          f"{per_tick:.4g} instructions per tick")
    print(f"  instructions per step: mean {mean:.1f} over {n_steps} steps, max {worst[0]:.1f} "
          f"(sample {worst[1]}, the slowest of {len(target['slow'])} candidates repeated "
          f"{target['slow'][0][1]} times) — targets: mean {MAX_INSTRUCTIONS}, max {WORST_INSTRUCTIONS}")
    totals = [sum(c.values()) for c in steps]
    mean_counts = {}
    for c in steps:
        for f, v in c.items():
            mean_counts[f] = mean_counts.get(f, 0) + v
    traced_worst = totals[worst[1]]
    print(f"  QEMU's instruction trace of the first {len(steps)} steps: mean "
          f"{sum(totals) / len(totals):.1f}, sample {worst[1]} {traced_worst} (SysTick: "
          f"{worst[0]:.1f}); the mean step by function: " + ", ".join(
              f"{f} {v / len(steps):.0f}" for f, v in grouped(mean_counts)[:8]))
    print(f"  sample {worst[1]} by function: " +
          ", ".join(f"{f} {v}" for f, v in grouped(steps[worst[1]])[:8]))
    # The two measurements agree up to the empty call's few instructions subtracted from SysTick's.
    if abs(traced_worst - worst[0]) > 0.01 * traced_worst + 10:
        problems.append(f"SysTick's count of sample {worst[1]} ({worst[0]:.1f}) and the trace's "
                        f"({traced_worst}) disagree: the timing method is broken")
    if not mean <= MAX_INSTRUCTIONS:
        problems.append(f"mean {mean:.0f} instructions per step > {MAX_INSTRUCTIONS}")
    if not worst[0] <= WORST_INSTRUCTIONS:
        problems.append(f"max {worst[0]:.0f} instructions per step > {WORST_INSTRUCTIONS}")

    # 4. Flash and RAM.
    (cf, cr), cobj = links["controller"]
    (bf, br), bobj = links["baseline"]
    flash, ram = cf - bf, cr - br
    ram_target = RAM_BASE + RAM_PER_SAMPLE * target["window"]
    extra = sorted(((v - bobj.get(o, 0), o) for o, v in cobj.items() if v != bobj.get(o, 0)),
                   reverse=True)
    print(f"  flash {flash} B (target {MAX_FLASH}), RAM {ram} B (target {ram_target} = "
          f"{RAM_BASE} + {RAM_PER_SAMPLE}*{target['window']}; state {target['state_bytes']} B)")
    frames = {}
    su = os.path.join(work, "controller", f"{name}.su")
    if os.path.exists(su):
        for line in open(su):
            f = line.split()
            if len(f) >= 2:
                frames[f[0].rsplit(":", 1)[-1]] = int(f[1])
    # Every function of the controller's object, summed: a bound on its deepest call chain
    # (the norm, once a separate 568 B frame for n = 20, is now inlined and sized for n).
    stack = sum(frames.values())
    print(f"  stack: {name}_step's own frame {frames.get(name + '_step', '?')} B, all the "
          f"controller's frames {stack} B (target {MAX_STACK}; -fstack-usage; not in the RAM "
          "figure, which is the state and static data)")
    print("  flash+RAM by object: " + ", ".join(f"{o} {s}" for s, o in extra))
    if flash > MAX_FLASH:
        problems.append(f"flash {flash} B > {MAX_FLASH} B")
    if ram > ram_target:
        problems.append(f"RAM {ram} B > {ram_target} B")
    if frames and stack > MAX_STACK:
        problems.append(f"stack {stack} B > {MAX_STACK} B")
    for p in problems:
        print("deploy.cortex_m4: FAIL: " + p)
    print("deploy.cortex_m4: " + ("FAIL" if problems else "PASS"))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
