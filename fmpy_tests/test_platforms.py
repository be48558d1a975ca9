"""Every platform of both FMUs (the list is `.ci/platforms`): each binary that can run here
runs the same scenarios through one C master (tests/c/platform_master.c, built for that
platform with zig cc): x86_64 Linux natively, aarch64 Linux under qemu-aarch64, Windows
under wine64. Their outputs are compared with the x86_64 Linux binary's, to 1e-12
relative. The macOS dylibs cannot run here: what can be read from them is checked with
llvm's tools (architectures, minimum macOS, install name, exported and imported symbols,
linked libraries), and the same export and import checks are made on every binary.

Run after `bash .ci/build-all` (which `.ci/run` runs): the FMUs of `.ci/setup.sh` carry only
the host's binary, and these tests then fail saying so.
"""

import functools
import os
import pathlib
import re
import shutil
import subprocess
import sys
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.util import fmu_info

from pmi import ROOT

FMUS = {2: ROOT / "target" / "fmu" / "PointMassImpact.fmu", 3: ROOT / "target" / "fmu" / "PointMassImpact-fmi3.fmu"}
WORK = ROOT / "target" / "platform-tests"

# Relative agreement of a platform's outputs with the x86_64 Linux binary's. The code is the
# same Rust compiled for each target with IEEE-754 double arithmetic and no fast-math, so
# +, -, *, / and sqrt round identically everywhere; what can differ is the C runtime's
# exp, sin, cos, atan2... (glibc on Linux, the UCRT on Windows), correctly rounded in
# neither, each within an ulp or so. 1e-12 leaves room for such last-bit differences to
# grow through the thousands of steps of a scenario while catching any real divergence.
RTOL = 1e-12


def platform_rows():
    rows = []
    for line in (ROOT / ".ci" / "platforms").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            target, floor, fmi2, fmi3, file, runner = line.split()
            rows.append(dict(target=target, floor=None if floor == "-" else floor, fmi2=None if fmi2 == "-" else fmi2,
                             fmi3=fmi3, file=file, runner=runner))
    return rows


ROWS = platform_rows()


def binaries(version):
    """(folder, file, row) of each binary of the FMU of a version; darwin64 once."""
    seen, out = set(), []
    for r in ROWS:
        folder = r["fmi2"] if version == 2 else r["fmi3"]
        if folder and folder not in seen:
            seen.add(folder)
            out.append((folder, r["file"], r))
    return out


def llvm(tool):
    found = shutil.which(tool) or next(iter(sorted(pathlib.Path("/usr/lib").glob(f"llvm-*/bin/{tool}"))), None)
    if not found:
        pytest.fail(f"{tool} not found: install Debian's llvm (.ci/run does)")
    return str(found)


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, check=True, **kw).stdout


@functools.lru_cache(maxsize=None)
def extracted(version):
    fmu = FMUS[version]
    if not fmu.exists():
        pytest.fail(f"{fmu} is missing: bash .ci/build-all builds it with every platform")
    dest = WORK / f"fmi{version}"
    shutil.rmtree(dest, ignore_errors=True)
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        missing = [f"binaries/{f}/{n}" for f, n, _ in binaries(version) if f"binaries/{f}/{n}" not in names]
        if missing:
            pytest.fail(f"{fmu.name} lacks {', '.join(missing)}: bash .ci/build-all builds every platform "
                        "(.ci/setup.sh and .ci/demo package only the host's)")
        z.extractall(dest)
    return dest


def library(version, folder, file):
    return extracted(version) / "binaries" / folder / file


# -- layout, fmu_info ----------------------------------------------------------------------

@pytest.mark.parametrize("version", [2, 3])
def test_each_fmu_carries_every_platform_and_fmu_info_lists_them(version):
    dest = extracted(version)
    on_disk = sorted(str(p.relative_to(dest)) for p in (dest / "binaries").rglob("*") if p.is_file())
    assert on_disk == sorted(f"binaries/{f}/{n}" for f, n, _ in binaries(version))
    with zipfile.ZipFile(FMUS[version]) as z:
        for f, n, _ in binaries(version):
            assert z.getinfo(f"binaries/{f}/{n}").compress_type == zipfile.ZIP_STORED
    info = fmu_info(str(FMUS[version]))
    line = next(l for l in info.splitlines() if l.strip().startswith("Platforms"))
    listed = set(line.split(None, 1)[1].replace(",", " ").split())
    # fmpy names FMI 3.0's tuples with FMI 2.0's folder names, and fmpy 0.3.32 knows no
    # aarch64 Linux (it cannot list, nor load, that binary: qemu runs it below).
    fmpy_name = {"x86_64-linux": "linux64", "x86_64-windows": "win64", "x86_64-darwin": "darwin64",
                 "aarch64-darwin": "darwin64", "aarch64-linux": None}
    expected = {fmpy_name.get(f, f) for f, _, _ in binaries(version)} - {None}
    assert listed == expected == {"linux64", "win64", "darwin64"}, info


# -- exports, imports, linked libraries -----------------------------------------------------

@functools.lru_cache(maxsize=None)
def expected_exports(version):
    """The x86_64 Linux binary's exports (test_fmu.py and test_fmi3.py hold them to the
    standards' lists): every other platform exports these and no other symbol."""
    folder = "linux64" if version == 2 else "x86_64-linux"
    out = run([llvm("llvm-nm"), "-D", "--defined-only", str(library(version, folder, "PointMassImpact.so"))])
    names = sorted(l.split()[-1] for l in out.splitlines() if l.strip())
    assert len(names) == (34 if version == 2 else 75) and all(n.startswith(f"fmi{version}") for n in names), names
    return names


def elf_symbols(path):
    out = run([llvm("llvm-nm"), "-D", "--defined-only", str(path)])
    exported = sorted(l.split()[-1] for l in out.splitlines() if l.strip())
    needed = re.findall(r"^\s+(\S+\.so[.0-9]*)$", run([llvm("llvm-readobj"), "--needed-libs", str(path)]), re.M)
    versions = set(re.findall(r"GLIBC_([0-9.]+)", run([llvm("llvm-objdump"), "-T", str(path)])))
    return exported, sorted(needed), versions


def pe_symbols(path):
    exports = run([llvm("llvm-readobj"), "--coff-exports", str(path)])
    exported = sorted(re.findall(r"^\s+Name: (\S+)$", exports, re.M))
    imports = run([llvm("llvm-readobj"), "--coff-imports", str(path)])
    dlls = sorted(set(re.findall(r"^\s+Name: (\S+\.dll)$", imports, re.M | re.I)))
    return exported, dlls, imports


def macho_symbols(path, arch):
    exported = sorted(l.split()[-1] for l in run([llvm("llvm-nm"), "--extern-only", "--defined-only", "--arch", arch,
                                                   str(path)]).splitlines() if l.strip() and not l.endswith(":"))
    headers = run([llvm("llvm-objdump"), "--macho", "--private-headers", "--arch", arch, str(path)])
    return exported, headers


@pytest.mark.parametrize("version", [2, 3])
def test_exports_are_the_fmi_functions_only_and_links_only_the_c_runtime(version):
    want = expected_exports(version)
    for folder, file, row in binaries(version):
        lib = library(version, folder, file)
        if file.endswith(".so"):
            exported, needed, glibc = elf_symbols(lib)
            assert exported == want, (folder, sorted(set(exported) ^ set(want)))
            # glibc only (libgcc_s for unwinding is linked statically by zig).
            assert set(needed) <= {"libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "librt.so.1",
                                   "ld-linux-x86-64.so.2", "ld-linux-aarch64.so.1"}, (folder, needed)
            assert glibc and max(tuple(map(int, v.split("."))) for v in glibc) <= (2, 17), (folder, glibc)
        elif file.endswith(".dll"):
            exported, dlls, imports = pe_symbols(lib)
            assert exported == want, (folder, sorted(set(exported) ^ set(want)))
            # kernel32 (and the API sets it forwards to, ntdll beneath it) and the UCRT's
            # API sets: nothing that is not on every Windows 10 and later.
            extra = [d for d in dlls if not (d.lower() in ("kernel32.dll", "ntdll.dll")
                                              or d.lower().startswith(("api-ms-win-crt-", "api-ms-win-core-")))]
            assert not extra, (folder, dlls)
            assert "msvcrt.dll" not in [d.lower() for d in dlls]
        else:
            arches = run([llvm("llvm-lipo"), "-archs", str(lib)]).split()
            expect_arches = sorted("x86_64" if r["target"].startswith("x86_64") else "arm64"
                                   for r in ROWS if (r["fmi2"] if version == 2 else r["fmi3"]) == folder)
            assert sorted(arches) == expect_arches, (folder, arches)
            for arch in arches:
                exported, headers = macho_symbols(lib, arch)
                assert exported == ["_" + n for n in want], (folder, arch, sorted(set(exported) ^ {"_" + n for n in want}))
                check_macho_headers(folder, arch, headers)


def check_macho_headers(folder, arch, headers):
    """Install name relative, only libSystem linked, minimum macOS 10.12 (x86_64) / 11.0 (arm64)."""
    commands = headers.split("Load command")
    id_dylib = [c for c in commands if "cmd LC_ID_DYLIB" in c]
    assert len(id_dylib) == 1 and "name @rpath/PointMassImpact.dylib " in id_dylib[0], (folder, arch, id_dylib)
    loaded = [re.search(r"name (\S+)", c).group(1) for c in commands if "cmd LC_LOAD_DYLIB" in c]
    assert loaded == ["/usr/lib/libSystem.B.dylib"], (folder, arch, loaded)
    minimum = None
    for c in commands:
        if "cmd LC_VERSION_MIN_MACOSX" in c:
            minimum = re.search(r"\n\s*version (\S+)", c).group(1)
        elif "cmd LC_BUILD_VERSION" in c:
            minimum = re.search(r"\n\s*minos (\S+)", c).group(1)
    assert minimum is not None, (folder, arch, headers)
    floor = (10, 12) if arch == "x86_64" else (11, 0)
    assert tuple(int(x) for x in minimum.split(".")[:2]) <= floor, (folder, arch, minimum)
    if arch == "arm64":
        # Apple silicon loads no unsigned arm64 code: the linker's ad-hoc signature is there.
        assert any("cmd LC_CODE_SIGNATURE" in c for c in commands), (folder, arch)


def test_the_universal_darwin64_dylib_is_both_darwin_builds():
    """FMI 2.0's darwin64 file is one universal (fat) Mach-O of an x86_64 and an arm64
    slice, so that it loads on Intel and Apple-silicon Macs (each slice's exports and load
    commands are checked above)."""
    lib = library(2, "darwin64", "PointMassImpact.dylib")
    info = run([llvm("llvm-lipo"), "-info", str(lib)])
    assert "Architectures in the fat file" in info and "x86_64" in info and "arm64" in info, info


# -- the C master on every runnable binary --------------------------------------------------

def zig_cc():
    return [sys.executable, "-m", "ziglang", "cc"]


@functools.lru_cache(maxsize=None)
def master(runner):
    """The C master built for a runner's platform (zig cc from the venv, -Werror)."""
    WORK.mkdir(parents=True, exist_ok=True)
    source = ROOT / "tests" / "c" / "platform_master.c"
    target, name = {"native": ("x86_64-linux-gnu.2.17", "master-x86_64-linux"),
                    "qemu": ("aarch64-linux-gnu.2.17", "master-aarch64-linux"),
                    "wine": ("x86_64-windows-gnu", "master-x86_64-windows.exe")}[runner]
    out = WORK / name
    libs = [] if runner == "wine" else ["-ldl"]
    r = subprocess.run(zig_cc() + ["-target", target, "-O1", "-std=c11", "-Wall", "-Wextra", "-Werror", "-o", str(out),
                                   str(source)] + libs, capture_output=True, text=True)
    assert r.returncode == 0, f"zig cc -target {target} {source.name}:\n{r.stderr}"
    return out


def wine_env():
    prefix = WORK / "wine-prefix"
    prefix.mkdir(parents=True, exist_ok=True)
    return dict(os.environ, WINEPREFIX=str(prefix), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")


def launcher(runner, exe):
    if runner == "native":
        return [str(exe)], None
    if runner == "qemu":
        qemu = shutil.which("qemu-aarch64") or pytest.fail("qemu-aarch64 missing: Debian's qemu-user (.ci/run installs it)")
        if not pathlib.Path("/usr/aarch64-linux-gnu/lib/ld-linux-aarch64.so.1").exists():
            pytest.fail("the aarch64 glibc is missing: Debian's libc6-arm64-cross (.ci/run installs it)")
        return [qemu, "-L", "/usr/aarch64-linux-gnu", str(exe)], None
    # Debian's wine64 puts its loader in /usr/lib/wine (the wine package links it to PATH).
    wine = shutil.which("wine64") or next((p for p in ["/usr/lib/wine/wine64"] if pathlib.Path(p).exists()), None) \
        or pytest.fail("wine64 missing: Debian's wine64 (.ci/run installs it)")
    return [wine, str(exe)], wine_env()


def host_path(runner, path):
    return "Z:" + str(path).replace("/", "\\") if runner == "wine" else str(path)


class Vars:
    def __init__(self, version):
        md = read_model_description(str(FMUS[version]))
        self.token = md.guid if version == 2 else md.instantiationToken
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.type = {v.name: v.type for v in md.modelVariables}
        self.real_outputs = [v.name for v in md.modelVariables
                             if v.causality in ("output", "calculatedParameter") and v.type in ("Real", "Float64")]


def script(version):
    """The scenarios, written with the model description's value references."""
    v = Vars(version)
    R = lambda names: " ".join(str(v.vr[n]) for n in names)  # noqa: E731
    reads = [f"get {R(v.real_outputs)}", f"int {R(['n_impacts', 'region'])}", f"string {v.vr['phase']}"]

    def setting(name, value):
        kind = {"Boolean": "bool"}.get(v.type[name], "real" if v.type[name] in ("Real", "Float64") else "enum")
        return f"{kind} {v.vr[name]} {value}"

    def case(title, values, steps, read_every=None):
        lines = [f"# {title}", "reset"] + [setting(n, x) for n, x in values.items()] + ["init"]
        h, n = steps
        every = read_every or n
        for _ in range(n // every):
            lines += [f"step {h!r} {every}"] + reads
        return lines

    lines = ["new platforms"]
    lines += case("paper Fig. 6 impact", {}, (1e-3, 10))
    lines += case("paper Fig. 6, the DEM default rule (equal_to_normal)", {"tangential_damping": 2}, (1e-4, 100))
    lines += case("target rule R_et = 0.05", {"tangential_damping": 3, "R_et_target": 0.05}, (2e-3, 5))
    lines += case("rigid-body rule per impact, k_t/k_n = 0.1", {"tangential_damping": 4, "k_t": 1e5}, (1e-3, 10))
    lines += case("sliding impact (phi = 0.3)", {"phi": 0.3}, (1e-3, 10))
    lines += case("zeta_t = 0", {"zeta_t": 0.0}, (1e-3, 10))
    lines += case("force separation, eq1 damping", {"separation": 2, "normal_damping": 2, "R_en": 0.5}, (1e-3, 10))
    lines += case("central-difference integrator", {"integrator": 2}, (1e-3, 10))
    slope = {"g": 9.81, "theta": 0.3, "phi": 0.6, "R_en": 0.5, "m": 10.0, "k_t": 1e5, "x3": 1.0, "v1": 0.3, "v3": 0.0,
             "F1_ext": 0.0}
    lines += case("bounces and settling on a 0.3 rad slope with gravity", slope, (0.01, 300), read_every=20)
    lines += case("zeta_t = 0 on the slope: slides to rest, then oscillates on its spring",
                  dict(slope, zeta_t=0.0), (0.01, 300), read_every=50)
    # A refused value: the status and the logged message (function, variable, range).
    # A refused value puts the instance in state error; fmi2Reset / fmi3Reset leave it.
    lines += ["# refused: R_en = 1.5", "reset", setting("R_en", 1.5), "reset", setting("zeta_t", "nan"), "reset",
              "init", "step 0.001 10"] + reads
    # FMU state: take one mid-run, serialize, deserialize, restore it and run on again.
    lines += ["# FMU state round trip", "reset"] + [setting(n, x) for n, x in slope.items()] + ["init", "step 0.01 50",
              "save", "step 0.01 50", "## straight"] + reads + ["serialize", "deserialize", "truncated", "restore",
              "step 0.01 50", "## restored"] + reads + ["reset", "restore", "step 0.01 50", "## reset_restored"] \
        + reads + ["## end", "free"]
    if version == 3:
        # FMI 3.0 early return: every touch-down and take-off on the slope met at its instant.
        lines += ["# early return at every event on the slope (FMI 3.0 event mode)", "new_events events"] \
            + [setting(n, x) for n, x in slope.items()] + ["init", "events 0.1 30"] + reads + ["free"]
    return "\n".join(lines) + "\n", v.token


@functools.lru_cache(maxsize=None)
def outputs(version, folder):
    """The master's output for one binary of an FMU."""
    row = next(r for f, _, r in binaries(version) if f == folder)
    text, token = script(version)
    lib = library(version, folder, row["file"])
    command, env = launcher(row["runner"], master(row["runner"]))
    r = subprocess.run(command + [str(version), host_path(row["runner"], lib), token], input=text, capture_output=True,
                       text=True, env=env, timeout=600)
    (WORK / f"fmi{version}-{folder}.out").write_text(r.stdout)
    assert r.returncode == 0, (folder, r.returncode, r.stderr[-2000:])
    return r.stdout.replace("\r\n", "\n")


RUNNABLE = [(version, f) for version in (2, 3) for f, _, r in binaries(version) if r["runner"] != "read"]


def test_the_native_outputs_are_what_the_scenarios_should_give():
    """The x86_64 Linux outputs everything else is compared with: every case ran, the
    refused value was refused with its message, the state round trip reproduced the run."""
    for version in (2, 3):
        out = outputs(version, "linux64" if version == 2 else "x86_64-linux")
        assert out.count("instantiated yes") == (1 if version == 2 else 2)
        sections = dict(re.findall(r"^# (.*)\n((?:(?!# ).*\n)*)", out, re.M))
        assert len(sections) == (12 if version == 2 else 13), list(sections)
        for title, body in sections.items():
            if not title.startswith("refused"):
                assert "status exit 0" in body and re.search(r"status (step|events) 0 after", body), (version, title,
                                                                                                  body[:500])
        refused = sections["refused: R_en = 1.5"]
        assert refused.count("status real 3\n") == 2 and "not allowed" not in refused, refused
        # ... and lost nothing: the run after the resets is the Fig. 6 impact's.
        assert refused.split("status step")[1] == sections["paper Fig. 6 impact"].split("status step")[1], refused
        assert re.search(r"log 3 logStatusError: fmi[23]Set(Real|Float64): .*R_en.*1\.5", refused), refused
        assert re.search(r"log 3 logStatusError: fmi[23]Set(Real|Float64): .*zeta_t.*NaN", refused, re.I), refused
        state = sections["FMU state round trip"]
        assert "status truncated 3" in state and "status restore 0" in state
        # 50 steps on from the saved state: straight on, after restoring the deserialized
        # copy, and after a reset and restoring it again: the same values to the bit.
        marks = dict(re.findall(r"^## (\w+)\n((?:(?!#).*\n)*)", state, re.M))
        values = {k: re.findall(r"^(?:real|int|string) .*$", b, re.M) for k, b in marks.items()}
        assert values["straight"] and values["straight"] == values["restored"] == values["reset_restored"], state
        impacts = int(re.findall(r"^int \d+ (\d+)$", sections["bounces and settling on a 0.3 rad slope with gravity"],
                                 re.M)[-2])
        assert impacts > 3
        if version == 3:
            early = sections["early return at every event on the slope (FMI 3.0 event mode)"]
            times = [float(t) for t in re.findall(r"^real 0 (\S+)$", early, re.M)]
            # Each touch-down and take-off ends a step early (more than one per impact).
            assert len(times) > 2 * impacts and times == sorted(times), early[:2000]
            assert re.search(rf"status events 0 after 30 steps, {len(times)} events", early), early[-500:]
            assert "status event 0" in early and "status stepmode 0" in early and "status update 0" in early


def numbers_and_text(out):
    nums, text = [], []
    for line in out.splitlines():
        m = re.fullmatch(r"real (\d+) (\S+)", line)
        if m:
            text.append(f"real {m.group(1)}")
            nums.append(float(m.group(2)))
        else:
            # Logged messages print values with Rust's formatting (same code, same text).
            text.append(line)
    return nums, text


@pytest.mark.parametrize("version,folder", [c for c in RUNNABLE if c[1] not in ("linux64", "x86_64-linux")])
def test_each_platform_gives_the_x86_64_linux_outputs(version, folder):
    ref = outputs(version, "linux64" if version == 2 else "x86_64-linux")
    out = outputs(version, folder)
    ref_nums, ref_text = numbers_and_text(ref)
    nums, text = numbers_and_text(out)
    assert text == ref_text, "\n".join(f"{a!r} != {b!r}" for a, b in zip(text, ref_text) if a != b)[:3000]
    worst = 0.0
    differing = 0
    for a, b in zip(nums, ref_nums):
        if a != b and not (a != a and b != b):
            differing += 1
            worst = max(worst, abs(a - b) / max(abs(b), 1e-300))
    assert worst <= RTOL, (folder, worst, differing)
    # Say how close: bit for bit, or how many values differ in their last bits.
    (WORK / f"fmi{version}-{folder}.compare").write_text(
        f"{len(nums)} values, {differing} differ from x86_64 Linux, worst relative {worst:.3g}\n")
    print(f"FMI {version}.0 {folder}: {len(nums)} values, {differing} differ, worst relative {worst:.3g}")


# -- a toolchain piece that cannot be had ---------------------------------------------------

def test_a_toolchain_piece_that_cannot_be_installed_is_named(tmp_path):
    """.ci/toolchain (sourced by .ci/build-all and .ci/run) stops with a message naming the
    piece and how to get it, here with a rustup and an apt-get that fail."""
    fake = tmp_path / "bin"
    fake.mkdir()
    for tool in ("rustup", "apt-get"):
        (fake / tool).write_text("#!/bin/sh\nexit 1\n")
        (fake / tool).chmod(0o755)
    env = dict(os.environ, PATH=f"{fake}:/usr/bin:/bin")
    cases = {
        "need_rust_target riscv64gc-unknown-linux-gnu": "the Rust standard library for riscv64gc-unknown-linux-gnu "
        "could not be installed; run `rustup target add riscv64gc-unknown-linux-gnu`",
        "need_apt no-such-tool-here wine64 'running the Windows DLLs'": "running the Windows DLLs needs "
        "`no-such-tool-here` from Debian's wine64, which could not be installed; install it (as root: apt-get install wine64)",
    }
    for call, message in cases.items():
        r = subprocess.run(["bash", "-c", f"set -euo pipefail; ROOT={ROOT}; VENV={ROOT}/.venv; "
                            f"source {ROOT}/.ci/toolchain; {call}; echo went on"], capture_output=True, text=True, env=env)
        assert r.returncode == 1 and "went on" not in r.stdout, (call, r.stdout, r.stderr)
        assert message in r.stderr and "The host-only build (bash .ci/setup.sh) does not need it." in r.stderr, r.stderr
