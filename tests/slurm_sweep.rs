//! Campaigns on a real Slurm: the test starts a single-node cluster from Debian's packages
//! (`slurm-wlm`, `munge`; `.ci/run` installs them) bound to 127.0.0.1, with its own munge key,
//! `slurm.conf`, ports, state and logs in a temporary folder; submits a small campaign as an
//! array of shards with `campaigns/slurm/sweep.sbatch` and `sbatch --wait`; merges the shards
//! with `sdh2 sweep merge` and compares the rows with the unsharded campaign's; and stops the
//! cluster again (also when an assertion fails).
//!
//! Needs root (munged and slurmd run as the invoking user, who must be SlurmUser); CI runs as
//! root. Without the Slurm binaries the test fails and says how to install them.

mod support;

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;
use support::cli::{root, sdh2, text};
use support::poll::{POLL, wait_for_every};

const CAMPAIGN: &str = "campaigns/cylinder.toml";
/// Rows of the test campaign (the first rows of the shipped 200-run campaign).
const RUNS: &str = "6";

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn find(bin: &str) -> PathBuf {
    for dir in ["/usr/sbin", "/usr/bin", "/sbin", "/bin"] {
        let p = Path::new(dir).join(bin);
        if p.exists() {
            return p;
        }
    }
    panic!("{bin} not found: install Slurm as .ci/run does (apt-get install slurm-wlm munge)");
}

/// The daemons' logs in `dir`, for failure messages.
fn daemon_logs(dir: &Path) -> String {
    ["munged.log", "slurmctld.log", "slurmd.log"]
        .iter()
        .map(|n| {
            format!(
                "== {n}\n{}",
                std::fs::read_to_string(dir.join(n)).unwrap_or_default()
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A one-node Slurm: munged, slurmctld and slurmd, children of this test, stopped on drop.
struct Cluster {
    dir: tempfile::TempDir,
    conf: PathBuf,
    daemons: Vec<(String, Child)>,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        // slurmd first (it may be running a task), then the controller, then munge.
        for (_, child) in self.daemons.iter_mut().rev() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

impl Cluster {
    fn logs(&self) -> String {
        daemon_logs(self.dir.path())
    }

    fn spawn(&mut self, name: &str, cmd: &mut Command) {
        // In the foreground the daemons log to stderr.
        let log = std::fs::File::create(self.dir.path().join(format!("{name}.log"))).unwrap();
        let child = cmd
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
        self.daemons.push((name.to_string(), child));
    }

    fn assert_running(&mut self) {
        for (name, child) in &mut self.daemons {
            if let Ok(Some(status)) = child.try_wait() {
                let logs = daemon_logs(self.dir.path());
                panic!("{name} exited ({status}):\n{logs}");
            }
        }
    }

    fn slurm(&self, bin: &str) -> Command {
        let mut c = Command::new(find(bin));
        c.env("SLURM_CONF", &self.conf);
        c
    }

    fn start() -> Cluster {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path().to_path_buf();
        let host = String::from_utf8(Command::new("hostname").arg("-s").output().unwrap().stdout)
            .unwrap()
            .trim()
            .to_string();
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        for sub in ["state", "spool", "munge"] {
            std::fs::create_dir(d.join(sub)).unwrap();
        }
        // munge: a fresh key readable by this user only, its own socket.
        let key = d.join("munge/munge.key");
        let mut bytes = vec![0u8; 1024];
        std::io::Read::read_exact(
            &mut std::fs::File::open("/dev/urandom").unwrap(),
            &mut bytes,
        )
        .unwrap();
        std::fs::write(&key, bytes).unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o600)).unwrap();
        std::fs::set_permissions(d.join("munge"), std::fs::Permissions::from_mode(0o711)).unwrap();
        let socket = d.join("munge/munge.socket");
        let conf = d.join("slurm.conf");
        let text = format!(
            "ClusterName=sdh2test
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ctld}
SlurmdPort={slurmd}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={socket}
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
InactiveLimit=0
MinJobAge=300
KillWait=5
NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN
PartitionName=ci Nodes={host} Default=YES MaxTime=INFINITE State=UP
",
            ctld = free_port(),
            slurmd = free_port(),
            socket = socket.display(),
            d = d.display(),
        );
        std::fs::write(&conf, text).unwrap();
        let mut c = Cluster {
            dir,
            conf,
            daemons: Vec::new(),
        };
        c.spawn(
            "munged",
            Command::new(find("munged"))
                .arg("--foreground")
                .arg("--force")
                .arg(format!("--key-file={}", key.display()))
                .arg(format!("--socket={}", socket.display()))
                .arg(format!(
                    "--pid-file={}",
                    d.join("munge/munged.pid").display()
                ))
                .arg(format!(
                    "--seed-file={}",
                    d.join("munge/munged.seed").display()
                )),
        );
        wait_for_every(
            "munged's socket",
            Duration::from_secs(20),
            POLL,
            || socket.exists().then_some(()),
            || c.logs(),
        );
        c.assert_running();
        let conf = c.conf.clone();
        c.spawn(
            "slurmctld",
            Command::new(find("slurmctld"))
                .args(["-D", "-i", "-f"])
                .arg(&conf),
        );
        c.spawn(
            "slurmd",
            Command::new(find("slurmd"))
                .args(["-D", "-N", &host, "-f"])
                .arg(&conf),
        );
        // sinfo is a process: asked every 0.5 s, not every poll.
        let state = std::cell::RefCell::new(String::new());
        let cluster = std::cell::RefCell::new(&mut c);
        wait_for_every(
            "the node idle in sinfo",
            Duration::from_secs(90),
            Duration::from_millis(500),
            || {
                let mut c = cluster.borrow_mut();
                c.assert_running();
                let o = c.slurm("sinfo").args(["-h", "-o", "%T"]).output().unwrap();
                let s = String::from_utf8_lossy(&o.stdout).trim().to_string();
                let up = o.status.success() && s.starts_with("idle");
                *state.borrow_mut() = s;
                up.then_some(())
            },
            || format!("state {:?}:\n{}", state.borrow(), cluster.borrow().logs()),
        );
        c
    }

    /// `sbatch --wait` of the shipped array script over `array` with extra environment.
    fn submit(&self, array: &str, out: &Path, env: &[(&str, &str)]) -> Output {
        std::fs::create_dir_all(out).unwrap();
        let mut c = self.slurm("sbatch");
        c.current_dir(root())
            .arg("--wait")
            .arg(format!("--array={array}"))
            .arg("--cpus-per-task=1")
            .arg("--time=00:10:00")
            .arg(format!("--output={}/task-%a.out", out.display()))
            .arg(root().join("campaigns/slurm/sweep.sbatch"))
            .env("CAMPAIGN", root().join(CAMPAIGN))
            .env("OUT", out)
            .env("SDH2", env!("CARGO_BIN_EXE_sdh2"))
            .env("RUNS", RUNS);
        for (k, v) in env {
            c.env(k, v);
        }
        c.output().unwrap()
    }
}

/// The array tasks' output files in `dir`, for failure messages.
fn task_outputs(dir: &Path) -> String {
    (0..3)
        .map(|i| {
            let p = dir.join(format!("task-{i}.out"));
            format!(
                "== {}\n{}",
                p.display(),
                std::fs::read_to_string(&p).unwrap_or_default()
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `runs.csv` without the `wall_s` column (the one field that differs between runs).
fn rows_without_wall_time(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let wall = header.iter().position(|h| *h == "wall_s").unwrap();
    std::iter::once(header.join(","))
        .chain(lines.map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != wall)
                .map(|(_, f)| f)
                .collect::<Vec<_>>()
                .join(",")
        }))
        .collect()
}

#[test]
fn a_slurm_array_gives_the_rows_of_the_unsharded_campaign() {
    let work = tempfile::tempdir().unwrap();
    let whole = work.path().join("whole");
    let o = sdh2(&[
        "sweep",
        root().join(CAMPAIGN).to_str().unwrap(),
        "--runs",
        RUNS,
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));

    let cluster = Cluster::start();
    let shards = work.path().join("shards");
    let o = cluster.submit("0-2", &shards, &[]);
    assert!(
        o.status.success(),
        "{}\n{}\n{}",
        text(&o),
        task_outputs(&shards),
        cluster.logs()
    );
    for i in 0..3 {
        assert!(
            shards.join(format!("shard-{i}/runs.csv")).exists(),
            "shard {i}"
        );
    }
    let merged = work.path().join("merged");
    let mut args = vec!["sweep".to_string(), "merge".to_string()];
    for i in 0..3 {
        args.push(shards.join(format!("shard-{i}")).display().to_string());
    }
    args.extend(["--out".to_string(), merged.display().to_string()]);
    let o = sdh2(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", text(&o));
    let rows = rows_without_wall_time(&merged);
    assert_eq!(rows.len(), 7, "a header and six rows");
    assert_eq!(rows, rows_without_wall_time(&whole));

    // A bad shard (three tasks told there are two shards): task 2 fails with sdh2's message,
    // sbatch --wait exits non-zero, and the good tasks' rows are all there.
    let bad = work.path().join("bad");
    let o = cluster.submit("0-2", &bad, &[("SHARDS", "2")]);
    assert!(!o.status.success(), "{}", text(&o));
    let log = std::fs::read_to_string(bad.join("task-2.out")).unwrap_or_default();
    assert!(log.contains("2/2") && log.contains("0 <= I < N"), "{log}");
    for i in 0..2 {
        let rows = rows_without_wall_time(&bad.join(format!("shard-{i}")));
        assert_eq!(rows.len(), 4, "shard {i} of 2: a header and three rows");
    }
    drop(cluster);
}
