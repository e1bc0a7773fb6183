//! Slurm for real: `scripts/sweep-array.slurm` on a one-node Slurm cluster started on this
//! machine, checked against the same sweep run in one process.
//!
//! As root, the test installs Debian's `slurm-wlm` and `munge` when a program of theirs is
//! missing, starts `munged`, `slurmctld` and `slurmd` on localhost from a temporary directory
//! (its own munge key and socket, free ports, no cgroups, no accounting), queues a 2-force x
//! 2-seed sweep in 2 shards with the script as a user would (`bash scripts/sweep-array.slurm`:
//! the array, then the merge after it), waits for the queue to empty, and compares the merged
//! directory with the unsharded sweep's: the same files, every one byte for byte but for the
//! `wall_time_s` column of `runs.csv` (the only wall-clock value, `src/sweep/output.rs`). The
//! daemons are stopped at the end, pass or fail; on a failure the directory and its logs are
//! kept and named. Not as root, it prints one line saying it is skipped (on stderr, past the
//! test harness's capture) and passes; but under `CI=true` (CI runs as root) a skip is a
//! failure: CI must run it.

use std::io::{Read, Write};
use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const SKIP: &str = "skipped: the Slurm test needs root to install slurm-wlm and munge \
                    (run: sudo cargo test --release --test slurm)";
/// The programs the test runs; any one missing means installing the packages.
const PROGRAMS: [&str; 8] = [
    "munged",
    "slurmctld",
    "slurmd",
    "sbatch",
    "squeue",
    "sinfo",
    "scontrol",
    "scancel",
];
/// The shards of the sweep (the array's tasks).
const SHARDS: usize = 2;
/// The sweep: 2 forces (0.3 N slips, 20 N holds) x 2 perturbed seeds, segregation only.
const GRID: &str = "--mission segregation --param gripper.force_n=0.3,20 --seeds 2 \
                    --perturb-position-m 0.01 --perturb-yaw-rad 0.087";
/// Runs in the grid.
const RUNS: usize = 4;
/// How long munged may take to make its socket and slurmd to register idle.
const UP_TIMEOUT: Duration = Duration::from_secs(60);
/// How long the array and the merge may take (about 5 s here).
const JOBS_TIMEOUT: Duration = Duration::from_secs(180);
/// How long a daemon may take to stop after SIGTERM before it is killed.
const STOP_TIMEOUT: Duration = Duration::from_secs(10);
const POLL: Duration = Duration::from_millis(250);

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Root by the effective uid in `/proc/self/status`, else by `id -u`.
fn is_root() -> bool {
    if let Ok(status) = std::fs::read_to_string("/proc/self/status") {
        if let Some(uids) = status.lines().find_map(|l| l.strip_prefix("Uid:")) {
            return uids.split_whitespace().nth(1) == Some("0");
        }
    }
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// `name` on PATH or in the sbin directories (not always on a root PATH).
fn find_program(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin", "/sbin", "/usr/bin", "/bin"].map(PathBuf::from))
        .map(|dir| dir.join(name))
        .find(|p| p.is_file())
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn run(command: &mut Command) -> Output {
    command
        .output()
        .unwrap_or_else(|e| panic!("cannot run {command:?}: {e}"))
}

/// The last `n` lines of a file, for failure messages.
fn tail(path: &Path, n: usize) -> String {
    match std::fs::read_to_string(path) {
        Ok(s) => {
            let lines: Vec<&str> = s.lines().collect();
            let from = lines.len().saturating_sub(n);
            format!(
                "--- {} (last {n} lines)\n{}",
                path.display(),
                lines[from..].join("\n")
            )
        }
        Err(e) => format!("--- {}: {e}", path.display()),
    }
}

/// Installs Debian's slurm-wlm and munge with apt-get when one of [`PROGRAMS`] is missing.
fn ensure_installed() {
    let missing: Vec<&str> = PROGRAMS
        .into_iter()
        .filter(|p| find_program(p).is_none())
        .collect();
    if missing.is_empty() {
        return;
    }
    println!(
        "slurm: {} missing: installing slurm-wlm and munge",
        missing.join(", ")
    );
    let apt = |args: &[&str]| {
        let out = run(Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .stdin(Stdio::null()));
        assert!(
            out.status.success(),
            "apt-get {} failed ({}):\n{}{}",
            args.join(" "),
            out.status,
            text(&out.stdout),
            text(&out.stderr)
        );
    };
    apt(&["update", "-qq"]);
    apt(&[
        "install",
        "-y",
        "-qq",
        "--no-install-recommends",
        "slurm-wlm",
        "munge",
    ]);
    let still: Vec<&str> = PROGRAMS
        .into_iter()
        .filter(|p| find_program(p).is_none())
        .collect();
    assert!(
        still.is_empty(),
        "installed slurm-wlm and munge, but {} still missing",
        still.join(", ")
    );
}

/// This machine's short host name: Slurm's node name.
fn short_hostname() -> String {
    let name = Command::new("hostname")
        .arg("-s")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| text(&o.stdout))
        .or_else(|| std::fs::read_to_string("/proc/sys/kernel/hostname").ok())
        .unwrap_or_default();
    let name = name
        .trim()
        .split('.')
        .next()
        .unwrap_or_default()
        .to_string();
    assert!(!name.is_empty(), "cannot tell this machine's host name");
    name
}

/// The CPUs this process may use (`nproc`).
fn cpus() -> usize {
    Command::new("nproc")
        .output()
        .ok()
        .and_then(|o| text(&o.stdout).trim().parse().ok())
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Two free TCP ports on localhost, for slurmctld and slurmd.
fn free_ports() -> (u16, u16) {
    let bind = || std::net::TcpListener::bind("127.0.0.1:0").expect("a free port on localhost");
    let (a, b) = (bind(), bind());
    let port = |l: &std::net::TcpListener| l.local_addr().expect("a bound port").port();
    (port(&a), port(&b))
}

/// A directory that every user can traverse (munged refuses a socket directory that is not).
fn make_dir(path: &Path) {
    std::fs::create_dir_all(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

/// A fresh munge key, readable by root only, as munged requires.
fn write_munge_key(path: &Path) {
    let mut key = [0u8; 1024];
    std::fs::File::open("/dev/urandom")
        .and_then(|mut f| f.read_exact(&mut key))
        .expect("1024 bytes from /dev/urandom");
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(path)
        .and_then(|mut f| f.write_all(&key))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

/// A minimal one-node slurm.conf: this machine, `cpus` CPUs, everything under `dir`.
fn slurm_conf(dir: &Path, node: &str, cpus: usize, ports: (u16, u16)) -> String {
    let d = dir.display();
    format!(
        "# Written by tests/suite/slurm.rs: a one-node cluster on localhost.
ClusterName=ur5cell-test
SlurmctldHost={node}(127.0.0.1)
SlurmctldPort={ctld}
SlurmdPort={slurmd}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={d}/munge/munge.socket
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/slurmctld.log
SlurmdLogFile={d}/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobContainerType=job_container/none
SwitchType=switch/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
ReturnToService=2
NodeName={node} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory=256 State=UNKNOWN
PartitionName=test Nodes={node} Default=YES MaxTime=INFINITE State=UP
",
        ctld = ports.0,
        slurmd = ports.1,
    )
}

/// A daemon this test started, in the foreground (so that it is this process's child).
struct Daemon {
    name: &'static str,
    child: Child,
    log: PathBuf,
}

/// The cluster: its directory, config and daemons. Dropping it cancels the jobs it queued and
/// stops the daemons (SIGTERM, then SIGKILL after [`STOP_TIMEOUT`]).
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    daemons: Vec<Daemon>,
    jobs: Vec<String>,
}

impl Cluster {
    /// Starts munged, slurmctld and slurmd in `dir` and waits until the node is idle.
    fn start(dir: &Path) -> Cluster {
        let node = short_hostname();
        let mut cluster = Cluster {
            dir: dir.to_path_buf(),
            conf: dir.join("slurm.conf"),
            daemons: Vec::new(),
            jobs: Vec::new(),
        };
        for sub in ["munge", "state", "spool"] {
            make_dir(&dir.join(sub));
        }
        let munge = dir.join("munge");
        write_munge_key(&munge.join("munge.key"));
        let socket = munge.join("munge.socket");
        let path = |p: &Path| p.display().to_string();
        cluster.spawn(
            "munged",
            &[
                "--foreground".into(),
                format!("--key-file={}", path(&munge.join("munge.key"))),
                format!("--socket={}", path(&socket)),
                format!("--pid-file={}", path(&munge.join("munged.pid"))),
                format!("--seed-file={}", path(&munge.join("munged.seed"))),
                format!("--log-file={}", path(&munge.join("munged.log"))),
            ],
            munge.join("munged.log"),
        );
        cluster.wait_until("munged's socket", |_| socket.exists());

        std::fs::write(&cluster.conf, slurm_conf(dir, &node, cpus(), free_ports()))
            .unwrap_or_else(|e| panic!("{}: {e}", cluster.conf.display()));
        let conf = path(&cluster.conf);
        cluster.spawn(
            "slurmctld",
            &["-D".into(), "-f".into(), conf.clone()],
            dir.join("slurmctld.log"),
        );
        cluster.spawn(
            "slurmd",
            &["-D".into(), "-f".into(), conf, "-N".into(), node.clone()],
            dir.join("slurmd.log"),
        );
        cluster.wait_until(&format!("node {node} idle in sinfo"), |c| {
            let out = c
                .command("sinfo")
                .args(["-h", "-N", "-n", &node, "-o", "%T"])
                .output();
            out.is_ok_and(|o| text(&o.stdout).trim() == "idle")
        });
        cluster
    }

    /// Starts `name` with `args`, its output appended to `<dir>/<name>.out`.
    fn spawn(&mut self, name: &'static str, args: &[String], log: PathBuf) {
        let out_path = self.dir.join(format!("{name}.out"));
        let out = std::fs::File::create(&out_path)
            .unwrap_or_else(|e| panic!("{}: {e}", out_path.display()));
        let err = out.try_clone().expect("a second handle on the output file");
        let child = self
            .command(name)
            .args(args)
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err)
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
        self.daemons.push(Daemon { name, child, log });
    }

    /// `program` with this cluster's config and none of the caller's Slurm variables (a test
    /// run inside a Slurm job must not look like an array task to the script).
    fn command(&self, program_name: &str) -> Command {
        let mut command =
            Command::new(find_program(program_name).unwrap_or_else(|| program_name.into()));
        for (key, _) in std::env::vars_os() {
            let key_text = key.to_string_lossy();
            if key_text.starts_with("SLURM_") || key_text.starts_with("SBATCH_") {
                command.env_remove(&key);
            }
        }
        command.env("SLURM_CONF", &self.conf);
        command
    }

    /// Polls `ready` until it holds; fails naming `what` if a daemon exits or [`UP_TIMEOUT`]
    /// passes.
    fn wait_until(&mut self, what: &str, ready: impl Fn(&Cluster) -> bool) {
        let start = Instant::now();
        loop {
            if ready(self) {
                return;
            }
            let exited = self
                .daemons
                .iter_mut()
                .find_map(|d| match d.child.try_wait() {
                    Ok(Some(status)) => Some((d.name, status)),
                    _ => None,
                });
            if let Some((name, status)) = exited {
                panic!(
                    "{name} exited ({status}) while waiting for {what}\n{}",
                    self.logs()
                );
            }
            if start.elapsed() > UP_TIMEOUT {
                let sinfo = self.command("sinfo").args(["-N", "-l"]).output();
                let reasons = self.command("sinfo").arg("-R").output();
                panic!(
                    "no {what} after {} s\nsinfo -N -l: {}\nsinfo -R: {}\n{}",
                    UP_TIMEOUT.as_secs(),
                    sinfo.map(|o| text(&o.stdout)).unwrap_or_default(),
                    reasons.map(|o| text(&o.stdout)).unwrap_or_default(),
                    self.logs()
                );
            }
            std::thread::sleep(POLL);
        }
    }

    /// The daemons' logs' last lines.
    fn logs(&self) -> String {
        self.daemons
            .iter()
            .flat_map(|d| {
                [
                    tail(&d.log, 15),
                    tail(&self.dir.join(format!("{}.out", d.name)), 5),
                ]
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// `squeue`'s jobs (`ID STATE REASON` lines).
    fn queue(&self) -> String {
        let out = run(self.command("squeue").args(["-h", "-o", "%i %T %r"]));
        assert!(out.status.success(), "squeue failed: {}", text(&out.stderr));
        text(&out.stdout).trim().to_string()
    }

    /// Waits until the queue is empty; fails with the queue and `logs` after `timeout`.
    fn wait_for_empty_queue(&self, timeout: Duration, logs: impl Fn() -> String) {
        let start = Instant::now();
        loop {
            let queue = self.queue();
            if queue.is_empty() {
                return;
            }
            assert!(
                start.elapsed() < timeout,
                "jobs still queued after {} s:\n{queue}\n{}\n{}",
                timeout.as_secs(),
                logs(),
                self.logs()
            );
            std::thread::sleep(POLL);
        }
    }

    /// `(job, state, exit code)` of every task of `job` (finished jobs stay known to
    /// slurmctld for MinJobAge, 300 s by default; there is no accounting).
    fn job_states(&self, job: &str) -> Vec<(String, String, String)> {
        let out = run(self.command("scontrol").args(["show", "job", "-o", job]));
        let field = |line: &str, key: &str| {
            line.split_whitespace()
                .find_map(|f| f.strip_prefix(key))
                .unwrap_or("?")
                .to_string()
        };
        text(&out.stdout)
            .lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                (
                    field(l, "JobId="),
                    field(l, "JobState="),
                    field(l, "ExitCode="),
                )
            })
            .collect()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if !self.jobs.is_empty() {
            let _ = self.command("scancel").args(&self.jobs).output();
            let start = Instant::now();
            while start.elapsed() < STOP_TIMEOUT {
                let queue = self.command("squeue").args(["-h"]).output();
                if queue.is_ok_and(|o| o.stdout.is_empty()) {
                    break;
                }
                std::thread::sleep(POLL);
            }
        }
        for d in self.daemons.iter_mut().rev() {
            let _ = Command::new("kill")
                .args(["-TERM", &d.child.id().to_string()])
                .output();
            let start = Instant::now();
            while matches!(d.child.try_wait(), Ok(None)) && start.elapsed() < STOP_TIMEOUT {
                std::thread::sleep(POLL);
            }
            if matches!(d.child.try_wait(), Ok(None)) {
                eprintln!("slurm: {} did not stop on SIGTERM: killing it", d.name);
                let _ = d.child.kill();
                let _ = d.child.wait();
            }
        }
        if std::thread::panicking() {
            eprintln!(
                "slurm: kept {} (slurm.conf, the daemons' logs, the jobs' logs in work/sweep-logs)",
                self.dir.display()
            );
        } else {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// Every file of `dir` (not its subdirectories), by name.
fn files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(Result::ok)
        .filter(|e| e.path().is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `runs.csv` without its last column, `wall_time_s`, which is checked to be the last.
fn runs_without_wall_time(dir: &Path) -> Vec<String> {
    let runs = text(&read(&dir.join("runs.csv")));
    let lines: Vec<&str> = runs.lines().collect();
    assert!(
        lines.first().is_some_and(|h| h.ends_with(",wall_time_s")),
        "{}: wall_time_s is not the last column: {:?}",
        dir.display(),
        lines.first()
    );
    lines
        .iter()
        .map(|l| l.rsplit_once(',').map_or(*l, |(rest, _)| rest).to_string())
        .collect()
}

/// Whether `CI` (the environment variable's value) says this is a CI run: `true` or `1`.
fn in_ci(ci: Option<&str>) -> bool {
    ci.is_some_and(|v| v.eq_ignore_ascii_case("true") || v == "1")
}

/// What a run that is not root does: `Ok` with the line it prints when it may skip, `Err`
/// with why it fails when it may not (under CI).
fn not_root(ci: Option<&str>) -> Result<&'static str, String> {
    if in_ci(ci) {
        Err(format!(
            "CI is set but the test is not root: CI must run the Slurm test, not skip it ({SKIP})"
        ))
    } else {
        Ok(SKIP)
    }
}

/// Whether the Slurm test skips: not root, and not under CI (where it panics instead).
fn skips() -> bool {
    if is_root() {
        return false;
    }
    match not_root(std::env::var("CI").ok().as_deref()) {
        // Straight to stderr: the harness captures `eprintln!` of a passing test.
        Ok(line) => {
            let _ = writeln!(std::io::stderr(), "{line}");
            true
        }
        Err(why) => panic!("{why}"),
    }
}

#[test]
fn not_root_it_skips_out_of_ci_and_fails_in_ci() {
    assert_eq!(not_root(None), Ok(SKIP));
    assert_eq!(not_root(Some("")), Ok(SKIP));
    assert_eq!(not_root(Some("false")), Ok(SKIP));
    for ci in ["true", "TRUE", "1"] {
        let err = not_root(Some(ci)).expect_err("under CI a skip fails");
        assert!(err.contains("CI must run the Slurm test"), "{err}");
    }
}

#[test]
fn a_sweep_sharded_on_slurm_merges_into_the_unsharded_sweep() {
    if skips() {
        return;
    }
    let start = Instant::now();
    ensure_installed();
    let installed_s = start.elapsed().as_secs_f64();

    let dir = std::env::temp_dir().join(format!("ur5cell-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    make_dir(&dir);
    let mut cluster = Cluster::start(&dir);
    let up_s = start.elapsed().as_secs_f64();

    // The jobs run in `work` (sbatch's default: the submitting directory), as from a checkout.
    let work = dir.join("work");
    make_dir(&work);
    let scene = repo().join("scenes/default.toml");
    let args = format!("--scene {} {GRID}", scene.display());
    let sweep = env!("CARGO_BIN_EXE_sweep");
    let script = repo().join("scripts/sweep-array.slurm");
    let queued = run(cluster
        .command("bash")
        .arg(&script)
        .arg("--cpus-per-task=1")
        .current_dir(&work)
        .env("SHARDS", SHARDS.to_string())
        .env("SWEEP_ARGS", &args)
        .env("OUT", "slurm-out")
        .env("SWEEP", sweep));
    let said = text(&queued.stdout);
    assert!(
        queued.status.success(),
        "bash {} failed ({}): {said}{}",
        script.display(),
        queued.status,
        text(&queued.stderr)
    );
    // "... queued array job A (N tasks, ...) and merge job M into ..."
    let job_after = |word: &str| {
        said.split(word)
            .nth(1)
            .and_then(|rest| rest.split_whitespace().next())
            .map(str::to_string)
            .unwrap_or_else(|| panic!("no `{word}` id in the script's output: {said}"))
    };
    let (array, merge) = (job_after("array job "), job_after("merge job "));
    cluster.jobs = vec![array.clone(), merge.clone()];

    let job_logs = || {
        let logs = work.join("sweep-logs");
        let mut names = files(&logs);
        names.retain(|n| n.ends_with(".out"));
        names
            .iter()
            .map(|n| tail(&logs.join(n), 10))
            .collect::<Vec<_>>()
            .join("\n")
    };
    cluster.wait_for_empty_queue(JOBS_TIMEOUT, job_logs);
    let jobs_s = start.elapsed().as_secs_f64();
    let states: Vec<_> = [&array, &merge]
        .iter()
        .flat_map(|j| cluster.job_states(j))
        .collect();
    assert_eq!(states.len(), SHARDS + 1, "jobs: {states:?}\n{}", job_logs());
    assert!(
        states
            .iter()
            .all(|(_, state, exit)| state == "COMPLETED" && exit == "0:0"),
        "not every job completed with exit code 0:0 (job, state, exit code): {states:?}\n{}",
        job_logs()
    );

    // The same grid in one process, from the same directory (sweep.json holds the scene path).
    let reference = run(Command::new(sweep)
        .args(args.split_whitespace())
        .args(["--out", "reference", "--quiet"])
        .current_dir(&work));
    assert!(
        reference.status.success(),
        "the unsharded sweep failed: {}",
        text(&reference.stderr)
    );
    let (merged, reference) = (work.join("slurm-out"), work.join("reference"));
    for shard in 1..=SHARDS {
        let shard_dir = merged.join(format!("shard-{shard}-of-{SHARDS}"));
        assert!(
            shard_dir.join("runs.csv").is_file(),
            "{} has no runs.csv",
            shard_dir.display()
        );
    }
    assert_eq!(
        files(&merged),
        files(&reference),
        "the merged directory's files"
    );
    let runs = runs_without_wall_time(&merged);
    assert_eq!(runs, runs_without_wall_time(&reference), "runs.csv differs");
    assert_eq!(runs.len(), RUNS + 1, "runs.csv: {runs:#?}");
    assert!(
        runs.iter().skip(1).all(|r| !r.contains(",error,")),
        "a run could not run: {runs:#?}"
    );
    for name in files(&reference).iter().filter(|n| *n != "runs.csv") {
        assert!(
            read(&merged.join(name)) == read(&reference.join(name)),
            "{name} differs between {} and {}",
            merged.display(),
            reference.display()
        );
    }
    println!(
        "slurm: packages ready at {installed_s:.1} s, node idle at {up_s:.1} s, \
         {SHARDS} shards and the merge done at {jobs_s:.1} s, compared at {:.1} s",
        start.elapsed().as_secs_f64()
    );
}
