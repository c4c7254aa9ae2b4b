#!/usr/bin/env python3
"""The Slurm recipe of docs/batch.md ("On a Slurm cluster", the one the README quotes), run on a
real single-node Slurm cluster that this test starts and stops itself:

* a temporary directory holds everything: a fresh MUNGE key and `munged` on its own socket, a
  slurm.conf of its own (SLURM_CONF; free loopback ports, the node at 127.0.0.1, no accounting,
  proctrack/linuxproc, task/none), `slurmctld -D` and `slurmd -D`; readiness is polled with
  `scontrol ping` and `sinfo` (bounded);
* the recipe's two code blocks are taken from docs/batch.md as written, with only what this
  machine needs changed (4 slices instead of 16, 1 CPU per task, the output directory in the
  temporary directory, `--wait` on the merge job so the test knows when it is done; each
  change must match exactly once, so an edited recipe is noticed), and run: `sbatch --array`
  of `regrasp batch corpus/ --shard I/N`, then the dependent `batch-merge` job;
* over a corpus of five fast shipped scenes, the merged summary must equal the summary of the
  unsharded `regrasp batch corpus/` with the same options, apart from `wall_time_s` (the only
  column that differs between two runs, docs/batch.md), as batch_test.py compares them; every
  slice's summary and log must be there.

Where Slurm cannot be started here (the packages missing, a daemon that does not come up), it
prints one line `slurm_test: SKIP: <reason>` and exits 77 (ctest's SKIP_RETURN_CODE). Every
daemon it started is stopped (its process group, and anything still running in the temporary
directory) and the directory removed, whatever happens.

Usage: slurm_test.py REGRASP_BINARY PROJECT_ROOT
"""
import csv
import getpass
import io
import os
import pathlib
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SKIP = 77
CORPUS = ("triangle", "square", "heptagon-slide", "hexagon-roll", "heptagon-contact")
SLICES = 4
SBIN = ("/usr/sbin", "/usr/local/sbin", "/sbin")


class Skip(Exception):
    pass


def which(name):
    return shutil.which(name) or shutil.which(name, path=os.pathsep.join(SBIN))


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def tail(path, lines=8):
    try:
        return " | ".join(pathlib.Path(path).read_text(errors="replace").strip().splitlines()[-lines:])
    except OSError:
        return "(no log)"


def poll(condition, timeout_s, what, log=None):
    """Polls condition() every 0.2 s until true; raises Skip (with the log's tail) after timeout_s."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.2)
    raise Skip(f"{what} within {timeout_s} s" + (f"; its log: {tail(log)}" if log else ""))


def read_summary(path):
    return list(csv.DictReader(io.StringIO(pathlib.Path(path).read_text())))


def without_times(rows):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def recipe_blocks(root):
    """The two ```sh blocks of docs/batch.md's "On a Slurm cluster": batch.sbatch and the submission."""
    text = (root / "docs" / "batch.md").read_text()
    section = text.split("### On a Slurm cluster", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```sh\n(.*?)```", section, re.S)
    if len(blocks) < 2:
        raise AssertionError("docs/batch.md: the Slurm section lost its two sh blocks")
    return blocks[0], blocks[1]


def substitute(text, changes, where, failures):
    for old, new, *times in changes:
        want = times[0] if times else 1
        if text.count(old) != want:
            failures.append(f"{where}: expected '{old}' {want} time(s), found {text.count(old)} (the recipe changed)")
        text = text.replace(old, new)
    return text


class Cluster:
    def __init__(self, tmp):
        self.tmp = tmp
        self.procs = []
        self.env = None

    def start(self, name, args, log):
        proc = subprocess.Popen(args, stdout=open(log, "ab"), stderr=subprocess.STDOUT, env=self.env,
                                start_new_session=True, cwd=self.tmp)
        self.procs.append((name, proc))
        return proc

    def up(self):
        tmp = self.tmp
        tools = {n: which(n) for n in ("munged", "munge", "unmunge", "slurmctld", "slurmd", "sbatch", "sinfo",
                                       "scontrol", "scancel")}
        missing = [n for n, p in tools.items() if not p]
        if missing:
            raise Skip(f"not installed: {' '.join(missing)} (Debian: apt-get install slurm-wlm munge)")
        self.tools = tools
        os.chmod(tmp, 0o711)  # munged wants its socket's directories searchable by all, writable by none
        for d in ("munge", "state", "spool", "run", "log"):
            (tmp / d).mkdir()
            os.chmod(tmp / d, 0o711 if d == "munge" else 0o700)
        key = tmp / "munge" / "munge.key"
        fd = os.open(key, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        os.write(fd, os.urandom(1024))
        os.close(fd)
        self.munge_socket = tmp / "munge" / "munge.socket"
        self.env = dict(os.environ, SLURM_CONF=str(tmp / "slurm.conf"))
        for k in [k for k in self.env if k.startswith(("SLURM_", "SBATCH_", "SRUN_")) and k != "SLURM_CONF"]:
            del self.env[k]  # this test may itself run inside a Slurm job
        munged = self.start("munged", [tools["munged"], "--foreground", f"--key-file={key}",
                                       f"--socket={self.munge_socket}", f"--pid-file={tmp / 'munge' / 'munged.pid'}",
                                       f"--log-file={tmp / 'log' / 'munged.log'}",
                                       f"--seed-file={tmp / 'munge' / 'munged.seed'}"], tmp / "log" / "munged.out")

        def munge_works():
            if munged.poll() is not None:
                raise Skip(f"munged exited with {munged.returncode}: {tail(tmp / 'log' / 'munged.out')}")
            cred = subprocess.run([tools["munge"], "-n", "-S", str(self.munge_socket)], capture_output=True)
            return cred.returncode == 0 and subprocess.run(
                [tools["unmunge"], "-S", str(self.munge_socket)], input=cred.stdout, capture_output=True).returncode == 0
        poll(munge_works, 30, "munged did not answer on its socket", tmp / "log" / "munged.log")

        host = socket.gethostname().split(".")[0]
        spec = subprocess.run([tools["slurmd"], "-C"], capture_output=True, text=True).stdout
        node = dict(re.findall(r"(\w+)=(\S+)", spec.splitlines()[0] if spec else ""))
        cpus = node.get("CPUs", str(len(os.sched_getaffinity(0))))
        hardware = " ".join(f"{k}={node[k]}" for k in ("Boards", "SocketsPerBoard", "CoresPerSocket", "ThreadsPerCore")
                            if k in node)
        memory = max(1, int(int(node.get("RealMemory", "2048")) * 0.9))
        user = getpass.getuser()
        (tmp / "slurm.conf").write_text(f"""\
# A single-node cluster for slurm_test.py; everything in {tmp}.
ClusterName=regrasp-test
SlurmctldHost={host}(127.0.0.1)
SlurmUser={user}
SlurmdUser={user}
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={self.munge_socket}
StateSaveLocation={tmp / 'state'}
SlurmdSpoolDir={tmp / 'spool'}
SlurmctldPidFile={tmp / 'run' / 'slurmctld.pid'}
SlurmdPidFile={tmp / 'run' / 'slurmd.pid'}
SlurmctldLogFile={tmp / 'log' / 'slurmctld.log'}
SlurmdLogFile={tmp / 'log' / 'slurmd.log'}
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
SwitchType=switch/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
CommunicationParameters=NoInAddrAny
ReturnToService=2
InactiveLimit=0
KillWait=5
MinJobAge=600
NodeName={host} NodeAddr=127.0.0.1 NodeHostname={host} CPUs={cpus} {hardware} RealMemory={memory} State=UNKNOWN
PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP
""")
        ctld = self.start("slurmctld", [tools["slurmctld"], "-D", "-i"], tmp / "log" / "slurmctld.out")
        slurmd = self.start("slurmd", [tools["slurmd"], "-D", "-N", host], tmp / "log" / "slurmd.out")

        def ready():
            for name, proc, log in (("slurmctld", ctld, "slurmctld"), ("slurmd", slurmd, "slurmd")):
                if proc.poll() is not None:
                    raise Skip(f"{name} exited with {proc.returncode}: {tail(tmp / 'log' / (log + '.out'))} "
                               f"{tail(tmp / 'log' / (log + '.log'))}")
            ping = subprocess.run([tools["scontrol"], "ping"], capture_output=True, text=True, env=self.env)
            if "UP" not in ping.stdout:
                return False
            state = subprocess.run([tools["sinfo"], "-h", "-N", "-o", "%t"], capture_output=True, text=True,
                                   env=self.env).stdout.split()
            return state == ["idle"]
        poll(ready, 60, "the node did not become idle", tmp / "log" / "slurmctld.log")

    def down(self):
        if self.env and self.procs:
            try:
                subprocess.run([self.tools["scancel"], "--user", getpass.getuser()], env=self.env,
                               capture_output=True, timeout=20)
            except (OSError, subprocess.SubprocessError):
                pass
        for name, proc in reversed(self.procs):
            if proc.poll() is None:
                try:
                    os.killpg(proc.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
        for name, proc in reversed(self.procs):
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        # slurmstepd and job processes leave slurmd's session: stop whatever still runs in tmp.
        for pid_dir in pathlib.Path("/proc").glob("[0-9]*"):
            try:
                if pathlib.Path(os.readlink(pid_dir / "cwd")).is_relative_to(self.tmp) and int(pid_dir.name) != os.getpid():
                    os.kill(int(pid_dir.name), signal.SIGKILL)
            except (OSError, ValueError):
                pass


def main():
    binary, root = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2]).resolve()
    failures = []
    started = time.monotonic()
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="regrasp-slurm-"))
    cluster = Cluster(tmp)
    try:
        try:
            cluster.up()
        except Skip as e:
            print(f"slurm_test: SKIP: {e}")
            return SKIP
        print(f"slurm_test: cluster up in {time.monotonic() - started:.1f} s")
        (tmp / "corpus").mkdir()
        for name in CORPUS:
            shutil.copy(root / "scenes" / f"{name}.yaml", tmp / "corpus" / f"{name}.yaml")
        (tmp / "bin").mkdir()
        (tmp / "bin" / "regrasp").symlink_to(binary)  # the recipe says `regrasp`
        env = dict(cluster.env, PATH=f"{tmp / 'bin'}{os.pathsep}{os.environ.get('PATH', '')}")

        script, submit = recipe_blocks(root)
        script = substitute(script, [("--array=0-15", f"--array=0-{SLICES - 1}"), ("N=16 ", f"N={SLICES} "),
                                     ("--cpus-per-task=8", "--cpus-per-task=1"), ("/shared/", f"{tmp}/shared/")],
                            "batch.sbatch", failures)
        submit = substitute(submit, [("--dependency=", "--wait --dependency="), ("/shared/", f"{tmp}/shared/", 2)],
                            "the submission", failures)
        (tmp / "batch.sbatch").write_text(script)
        (tmp / "submit.sh").write_text("set -euo pipefail\n" + submit)
        t0 = time.monotonic()
        r = subprocess.run(["bash", "submit.sh"], cwd=tmp, env=env, capture_output=True, text=True, timeout=900)
        print(f"slurm_test: the array and the merge job ran in {time.monotonic() - t0:.1f} s")
        if r.returncode != 0:
            failures.append(f"the submission: exit {r.returncode}: {r.stdout} {r.stderr}")

        run_dir, merged_dir = tmp / "shared" / "run1", tmp / "shared" / "run1-all"
        names = sorted(p.name for p in run_dir.glob("summary*.csv")) if run_dir.is_dir() else []
        want = [f"summary-{i}-of-{SLICES}.csv" for i in range(SLICES)]
        if names != want:
            failures.append(f"slice summaries {names}, expected {want}")
        logs = sorted((tmp / "logs").glob("regrasp-batch-*.log"))
        if len(logs) != SLICES:
            failures.append(f"{len(logs)} task logs in logs/, expected {SLICES}: {[p.name for p in logs]}")
        for log in logs:
            if "regrasp batch:" not in log.read_text():
                failures.append(f"{log.name}: no batch progress: {tail(log)}")
        merge_logs = list(tmp.glob("slurm-*.out"))
        merge_text = "".join(p.read_text() for p in merge_logs)
        if len(merge_logs) != 1 or "warning" in merge_text or not (merged_dir / "summary.csv").is_file():
            failures.append(f"the merge job: logs {[p.name for p in merge_logs]}: {merge_text.strip()!r}")

        whole = subprocess.run([str(binary), "batch", "corpus/", "--out", tmp / "whole", "--timeout", "600"],
                               cwd=tmp, env=cluster.env, capture_output=True, text=True, timeout=600)
        if whole.returncode != 0:
            failures.append(f"the unsharded batch: exit {whole.returncode}: {whole.stderr}")
        if (merged_dir / "summary.csv").is_file() and (tmp / "whole" / "summary.csv").is_file():
            merged, unsharded = read_summary(merged_dir / "summary.csv"), read_summary(tmp / "whole" / "summary.csv")
            if [r["file"] for r in unsharded] != [f"corpus/{n}.yaml" for n in sorted(CORPUS)]:
                failures.append(f"the unsharded rows: {[r['file'] for r in unsharded]}")
            if without_times(merged) != without_times(unsharded):
                failures.append("the merged summary differs from the unsharded one (apart from wall_time_s):\n"
                                f"{(merged_dir / 'summary.csv').read_text()}\n{(tmp / 'whole' / 'summary.csv').read_text()}")
            statuses = sorted({r["status"] for r in merged})
            print(f"slurm_test: {len(merged)} rows merged from {SLICES} slices, statuses {statuses}")
        if failures:
            for name in ("slurmctld.log", "slurmd.log"):
                print(f"{name}: {tail(tmp / 'log' / name, 15)}")
    finally:
        cluster.down()
        shutil.rmtree(tmp, ignore_errors=True)

    for f in failures:
        print("FAIL:", f)
    print(f"slurm_test: {len(failures)} failure(s) in {time.monotonic() - started:.1f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
