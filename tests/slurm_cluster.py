"""A private single-node Slurm cluster for the farm test: Debian's own packages (slurmctld,
slurmd, slurm-client, munge; scripts/test.sh installs them where it runs as root), started on
this machine with no cgroups (ProctrackType=proctrack/linuxproc) and a munge daemon, a key,
ports and state of its own, so that nothing of the machine's own configuration is read or
changed and two runs at once do not meet.

``cluster()`` yields the environment the client commands (sbatch, sinfo) need, or raises
``Unavailable`` saying why the scheduler cannot start here (the test is then skipped with it).
"""
from __future__ import annotations

import contextlib
import os
import shutil
import socket
import subprocess
import tempfile
import time
from typing import Dict, Iterator, List

DAEMONS = {"slurmctld": "/usr/sbin/slurmctld", "slurmd": "/usr/sbin/slurmd", "munged": "/usr/sbin/munged"}
CLIENTS = ("sbatch", "sinfo", "scontrol", "munge", "unmunge")


class Unavailable(Exception):
    """The scheduler cannot start on this machine: the reason."""


def _free_ports(n: int) -> List[int]:
    socks = []
    try:
        for _ in range(n):
            s = socket.socket()
            s.bind(("127.0.0.1", 0))
            socks.append(s)
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def _memory_mb() -> int:
    with open("/proc/meminfo") as fh:
        for line in fh:
            if line.startswith("MemTotal:"):
                return max(1, int(line.split()[1]) // 1024 - 512)
    return 1024


def _run(args: List[str], env: Dict[str, str], timeout: float = 30) -> subprocess.CompletedProcess:
    return subprocess.run(args, env=env, check=False, capture_output=True, text=True, timeout=timeout)


def _tail(path: str, n: int = 5) -> str:
    with contextlib.suppress(OSError), open(path, errors="replace") as fh:
        return " | ".join(line.strip() for line in fh.readlines()[-n:])
    return "(no log)"


def check_available() -> None:
    """Raise Unavailable unless the packages are installed and this process may start them."""
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        raise Unavailable("the single-node Slurm cluster runs its daemons as root; this is not root")
    missing = [name for name, path in DAEMONS.items() if not os.access(path, os.X_OK)]
    missing += [c for c in CLIENTS if shutil.which(c) is None]
    if missing:
        raise Unavailable(f"Slurm or munge is not installed ({', '.join(missing)} missing; "
                          "scripts/test.sh installs slurmctld, slurmd, slurm-client and munge "
                          "with apt-get when it runs as root on Debian or Ubuntu)")
    try:
        import pwd
        pwd.getpwnam("munge")
    except KeyError:
        raise Unavailable("the munge user does not exist (the munge package makes it)") from None


@contextlib.contextmanager
def cluster(startup_timeout: float = 30) -> Iterator[Dict[str, str]]:
    check_available()
    import pwd
    munge_user = pwd.getpwnam("munge")
    state = tempfile.mkdtemp(prefix="maxpath-slurm-")
    os.chmod(state, 0o755)  # munged, running as munge, reaches its socket through it
    keys, run = os.path.join(state, "munge-key"), os.path.join(state, "munge-run")
    for d, mode in ((keys, 0o700), (run, 0o755)):
        os.mkdir(d)
        os.chown(d, munge_user.pw_uid, munge_user.pw_gid)
        os.chmod(d, mode)
    key = os.path.join(keys, "munge.key")
    with open(key, "wb") as fh:
        fh.write(os.urandom(1024))
    os.chown(key, munge_user.pw_uid, munge_user.pw_gid)
    os.chmod(key, 0o400)
    sock = os.path.join(run, "munge.socket")
    host = socket.gethostname().split(".")[0]
    ctld_port, d_port = _free_ports(2)
    spool = os.path.join(state, "spool")
    os.mkdir(spool)
    conf = os.path.join(state, "slurm.conf")
    lines = [
        "ClusterName=ci", f"SlurmctldHost={host}(127.0.0.1)", "SlurmUser=root",
        f"SlurmctldPort={ctld_port}", f"SlurmdPort={d_port}",
        "AuthType=auth/munge", "CredType=cred/munge", f"AuthInfo=socket={sock}",
        "ProctrackType=proctrack/linuxproc", "TaskPlugin=task/none",
        "JobAcctGatherType=jobacct_gather/none", "AccountingStorageType=accounting_storage/none",
        "SelectType=select/cons_tres", "SelectTypeParameters=CR_Core",
        "SchedulerParameters=batch_sched_delay=0", "SlurmdParameters=config_overrides",
        "ReturnToService=2", "MailProg=/bin/true", "MinJobAge=2",
        f"SlurmdSpoolDir={spool}/d", f"StateSaveLocation={spool}/ctld",
        f"SlurmctldPidFile={state}/slurmctld.pid", f"SlurmdPidFile={state}/slurmd.pid",
        f"SlurmctldLogFile={state}/slurmctld.log", f"SlurmdLogFile={state}/slurmd.log",
        f"NodeName={host} NodeAddr=127.0.0.1 CPUs={os.cpu_count() or 1} RealMemory={_memory_mb()} "
        "State=UNKNOWN",
        "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP",
    ]
    with open(conf, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    with open(os.path.join(state, "cgroup.conf"), "w") as fh:
        fh.write("CgroupPlugin=cgroup/v1\n")
    env = dict(os.environ, SLURM_CONF=conf)
    started: List[str] = []
    try:
        r = _run(["runuser", "-u", "munge", "--", DAEMONS["munged"], f"--socket={sock}",
                  f"--key-file={key}", f"--pid-file={run}/munged.pid",
                  f"--log-file={keys}/munged.log", f"--seed-file={keys}/munged.seed"], env)
        if r.returncode != 0:
            raise Unavailable(f"munged did not start: {(r.stderr or r.stdout).strip()}")
        started.append("munged")
        cred = subprocess.run(["munge", "-n", "-S", sock], check=False, capture_output=True, timeout=10)
        check = subprocess.run(["unmunge", "-S", sock], input=cred.stdout, check=False,
                               capture_output=True, timeout=10)
        if check.returncode != 0:
            raise Unavailable(f"munge does not work here: {check.stderr.decode(errors='replace').strip()}")
        for name, args in (("slurmctld", [DAEMONS["slurmctld"], "-c"]), ("slurmd", [DAEMONS["slurmd"]])):
            r = _run(args, env)
            if r.returncode != 0:
                raise Unavailable(f"{name} did not start: {(r.stderr or r.stdout).strip()} "
                                  f"(log: {_tail(os.path.join(state, name + '.log'))})")
            started.append(name)
        deadline = time.monotonic() + startup_timeout
        node = ""
        while time.monotonic() < deadline:
            r = _run(["sinfo", "-h", "-N", "-o", "%T"], env, timeout=10)
            node = r.stdout.strip()
            if node == "idle":
                break
            time.sleep(0.3)
        else:
            raise Unavailable(f"the Slurm node did not become idle in {startup_timeout:g} s "
                              f"(state {node or 'unknown'}; slurmd log: "
                              f"{_tail(os.path.join(state, 'slurmd.log'))})")
        yield env
    finally:
        if "slurmctld" in started:
            pids = _pids([os.path.join(state, f) for f in ("slurmctld.pid", "slurmd.pid")])
            with contextlib.suppress(subprocess.TimeoutExpired, OSError):
                _run(["scontrol", "shutdown"], env, timeout=20)  # slurmctld and its slurmd
            _wait_gone(pids)
        if "munged" in started:
            with contextlib.suppress(subprocess.TimeoutExpired, OSError):
                _run(["runuser", "-u", "munge", "--", DAEMONS["munged"], "--stop", f"--socket={sock}"],
                     env, timeout=20)
        shutil.rmtree(state, ignore_errors=True)


def _pids(pid_files: List[str]) -> List[int]:
    pids = []
    for f in pid_files:
        with contextlib.suppress(OSError, ValueError), open(f) as fh:
            pids.append(int(fh.read().strip()))
    return pids


def _wait_gone(pids: List[int], timeout: float = 15) -> None:
    """Wait until the daemons have exited; kill what is left."""
    deadline = time.monotonic() + timeout
    for pid in pids:
        while time.monotonic() < deadline:
            try:
                os.kill(pid, 0)
            except OSError:
                break
            time.sleep(0.1)
        else:
            with contextlib.suppress(OSError):
                os.kill(pid, 9)
