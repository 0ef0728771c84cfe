//! Render farms on real schedulers: `--shard auto` from each scheduler's variables, and the
//! recipes of examples/farm run as a user would run them: on a single-node Slurm started here
//! (munge, slurmctld and slurmd with their state in a temporary directory, stopped by PID), and
//! with GNU parallel. Their GIF and PNG must equal a single machine's. Without the programs the
//! tests skip with a message, and fail under CI=true (`.ci/run` installs them).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::*;

/// The scheduler variables `--shard auto` reads, removed so the host's cannot leak in.
const VARIABLES: [&str; 8] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
    "JOB_COMPLETION_INDEX",
    "PARALLEL_SEQ",
    "SLURM_JOB_ID",
];

/// Tiny frames: the schedulers, not the renders, are under test.
const FLAGS: &str = "--size 40x12 --iterations 2000";

fn stratus() -> String {
    root().join("scenes/stratus.ron").to_str().unwrap().into()
}

/// Whether `program` is on PATH.
fn found(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Whether the tools are here; without them the test skips (it fails under CI=true).
fn have(programs: &[&str], why: &str) -> bool {
    let missing: Vec<&&str> = programs.iter().filter(|p| !found(p)).collect();
    if missing.is_empty() {
        return true;
    }
    let message =
        format!("{why}: {missing:?} missing (Debian: apt-get install slurm-wlm munge parallel)");
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{message}; .ci/run installs them"
    );
    eprintln!("skipped: {message}");
    false
}

fn render_auto(env: &[(&str, &str)], extra: &[&str], out: &Path) -> std::process::Output {
    let s = stratus();
    let mut cmd = nimbus();
    for v in VARIABLES {
        cmd.env_remove(v);
    }
    cmd.args(["render", &s, "-o", out.to_str().unwrap(), "--shard", "auto"])
        .args(FLAGS.split(' '))
        .args(extra)
        .envs(env.iter().copied())
        .output()
        .unwrap()
}

#[test]
fn shard_auto_takes_the_shard_from_the_scheduler_or_says_which_variables_it_read() {
    let tmp = tempfile::tempdir().unwrap();
    // --array=5-11:3, task 8: shard 2 of 3, frames 32..64 of 97 (as --shard 2/3).
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "8"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
        ("SLURM_ARRAY_TASK_MIN", "5"),
        ("SLURM_ARRAY_TASK_MAX", "11"),
        ("SLURM_ARRAY_TASK_STEP", "3"),
    ];
    let out = tmp.path().join("slurm");
    let r = render_auto(&slurm, &[], &out);
    assert!(r.status.success(), "{}", stderr(&r));
    let pngs = |d: &Path| -> Vec<String> {
        entries(d)
            .into_iter()
            .filter(|e| e.ends_with(".png"))
            .collect()
    };
    let got = pngs(&out);
    assert_eq!(got.first().map(String::as_str), Some("stratus_00032.png"));
    assert_eq!(got.last().map(String::as_str), Some("stratus_00063.png"));
    assert_eq!(got.len(), 32);
    // Kubernetes: index 1 of --shards 3 is the same shard.
    let k8s = tmp.path().join("k8s");
    let r = render_auto(&[("JOB_COMPLETION_INDEX", "1")], &["--shards", "3"], &k8s);
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(pngs(&k8s), got);
    // Refusals name the variables: none set, no --shards, an index list, a disagreement.
    let mut list = slurm;
    list[0].1 = "3";
    list[2].1 = "1";
    list[3].1 = "7";
    list[4].1 = "1";
    let mut both = slurm.to_vec();
    both.push(("PARALLEL_SEQ", "3"));
    for (env, extra, needle) in [
        (
            &[][..],
            &[][..],
            "--shard auto found none of the scheduler variables SLURM_ARRAY_TASK_ID",
        ),
        (
            &[("JOB_COMPLETION_INDEX", "1")][..],
            &[][..],
            "give --shards N",
        ),
        (
            &[("PARALLEL_SEQ", "5")][..],
            &["--shards", "4"][..],
            "PARALLEL_SEQ=5 is out of range",
        ),
        (
            &list[..],
            &[][..],
            "the Slurm array is not an arithmetic range",
        ),
        (
            &slurm[..],
            &["--shards", "4"][..],
            "--shards 4 disagrees with SLURM_ARRAY_TASK_COUNT=3",
        ),
        (&both[..], &[][..], "the scheduler variables disagree"),
    ] {
        let dir = tmp.path().join("refused");
        let r = render_auto(env, extra, &dir);
        assert_eq!(r.status.code(), Some(2), "{env:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(needle), "{env:?}: {}", stderr(&r));
        assert!(!dir.exists(), "{env:?} wrote {:?}", entries(&dir));
    }
}

/// A single machine's frames (and GIF) and frame 2, to compare the farms' with.
fn single_machine(dir: &Path) -> (PathBuf, PathBuf) {
    let s = stratus();
    let out = dir.join("single");
    let r = run(&[
        &["render", &s, "-o", out.to_str().unwrap(), "--gif"][..],
        &FLAGS.split(' ').collect::<Vec<_>>(),
    ]
    .concat());
    assert!(r.status.success(), "{}", stderr(&r));
    (out.join("stratus.gif"), out.join("stratus_00002.png"))
}

fn gif_frames(path: &Path) -> Vec<Vec<u8>> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut dec = opts.read_info(file).unwrap();
    let mut out = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        out.push(f.buffer.to_vec());
    }
    out
}

fn recipe(path: &str) -> String {
    root()
        .join("examples/farm")
        .join(path)
        .to_str()
        .unwrap()
        .into()
}

#[test]
fn gnu_parallel_recipes_match_a_single_machine() {
    if !have(&["parallel"], "the GNU parallel recipes") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let (gif, png) = single_machine(tmp.path());
    let nimbus_bin = env!("CARGO_BIN_EXE_nimbus");
    let script = |name: &str, env: &[(&str, String)]| {
        let mut cmd = Command::new("bash");
        for v in VARIABLES {
            cmd.env_remove(v);
        }
        let r = cmd
            .arg(recipe(name))
            .current_dir(tmp.path())
            .env("NIMBUS", nimbus_bin)
            .env("SCENE", stratus())
            .env("FLAGS", FLAGS)
            .env("JOBS", "3")
            .envs(env.iter().map(|(k, v)| (*k, v)))
            .output()
            .unwrap();
        assert!(r.status.success(), "{name}: {}", stderr(&r));
    };
    let frames = tmp.path().join("frames");
    script(
        "parallel/frames.sh",
        &[("OUT", frames.display().to_string())],
    );
    assert_eq!(gif_frames(&frames.join("stratus.gif")), gif_frames(&gif));
    let poster = tmp.path().join("poster.png");
    script(
        "parallel/poster.sh",
        &[
            ("FRAME", "2".into()),
            ("PARTS", tmp.path().join("parts").display().to_string()),
            ("POSTER", poster.display().to_string()),
        ],
    );
    assert!(std::fs::read(&poster).unwrap() == std::fs::read(&png).unwrap());
}

/// A single-node Slurm (munged, slurmctld, slurmd) with everything in a temporary directory,
/// stopped by PID when dropped.
struct Slurm {
    dir: tempfile::TempDir,
    conf: PathBuf,
    daemons: Vec<(&'static str, Child)>,
}

impl Slurm {
    fn start() -> Slurm {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // munged wants its socket's directory reachable by everyone, its key private.
        set_mode(d, 0o755);
        for (sub, mode) in [
            ("key", 0o700),
            ("socket", 0o755),
            ("state", 0o700),
            ("spool", 0o755),
        ] {
            std::fs::create_dir(d.join(sub)).unwrap();
            set_mode(&d.join(sub), mode);
        }
        let mut key = vec![0u8; 1024];
        std::io::Read::read_exact(&mut std::fs::File::open("/dev/urandom").unwrap(), &mut key)
            .unwrap();
        std::fs::write(d.join("key/munge.key"), key).unwrap();
        set_mode(&d.join("key/munge.key"), 0o600);
        let socket = d.join("socket/munge.socket");
        let host = hostname();
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let [ctld_port, node_port] = [free_port(), free_port()];
        let p = |s: &str| d.join(s).display().to_string();
        let conf = format!(
            "ClusterName=nimbustest\nSlurmctldHost={host}(127.0.0.1)\nSlurmUser=root\n\
             SlurmdUser=root\nSlurmctldPort={ctld_port}\nSlurmdPort={node_port}\n\
             AuthType=auth/munge\nAuthInfo=socket={}\nCredType=cred/munge\n\
             StateSaveLocation={}\nSlurmdSpoolDir={}\nSlurmctldPidFile={}\nSlurmdPidFile={}\n\
             SlurmctldLogFile={}\nSlurmdLogFile={}\nProctrackType=proctrack/linuxproc\n\
             TaskPlugin=task/none\nSchedulerType=sched/builtin\nSelectType=select/cons_tres\n\
             SelectTypeParameters=CR_Core\nReturnToService=2\nMpiDefault=none\n\
             JobCompType=jobcomp/none\nAccountingStorageType=accounting_storage/none\n\
             JobAcctGatherType=jobacct_gather/none\n\
             NodeName=nimbusnode NodeHostname={host} NodeAddr=127.0.0.1 CPUs={cpus} \
             RealMemory=1000 State=UNKNOWN\n\
             PartitionName=farm Nodes=nimbusnode Default=YES MaxTime=INFINITE State=UP\n",
            socket.display(),
            p("state"),
            p("spool"),
            p("slurmctld.pid"),
            p("slurmd.pid"),
            p("slurmctld.log"),
            p("slurmd.log"),
        );
        let conf_path = d.join("slurm.conf");
        std::fs::write(&conf_path, conf).unwrap();
        let mut slurm = Slurm {
            conf: conf_path.clone(),
            dir,
            daemons: Vec::new(),
        };
        let d = slurm.dir.path().to_path_buf();
        let log = |name: &str| std::fs::File::create(d.join(name)).unwrap();
        let spawn = |cmd: &mut Command, out: &str| {
            cmd.stdout(log(out))
                .stderr(log(&format!("{out}.err")))
                .spawn()
                .unwrap()
        };
        let munged = spawn(
            Command::new("munged").args([
                "-F".to_string(),
                format!("--key-file={}", d.join("key/munge.key").display()),
                format!("--socket={}", socket.display()),
                format!("--pid-file={}", d.join("key/munged.pid").display()),
                format!("--log-file={}", d.join("key/munged.log").display()),
                format!("--seed-file={}", d.join("key/munged.seed").display()),
            ]),
            "munged.out",
        );
        slurm.daemons.push(("munged", munged));
        wait_for(Duration::from_secs(10), "munged's socket", || {
            socket.exists()
        });
        let conf = conf_path.to_str().unwrap();
        let ctld = spawn(
            Command::new("slurmctld").args(["-D", "-i", "-f", conf]),
            "slurmctld.out",
        );
        slurm.daemons.push(("slurmctld", ctld));
        let node = spawn(
            Command::new("slurmd").args(["-D", "-f", conf, "-N", "nimbusnode"]),
            "slurmd.out",
        );
        slurm.daemons.push(("slurmd", node));
        wait_for(Duration::from_secs(60), "the node to be idle", || {
            slurm
                .command("sinfo")
                .args(["-h", "-o", "%T"])
                .output()
                .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "idle")
        });
        slurm
    }

    /// A Slurm client command of this cluster.
    fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        for v in VARIABLES {
            c.env_remove(v);
        }
        c
    }

    /// Waits for job `id` to finish and returns its state (COMPLETED, FAILED, ...).
    fn wait(&self, id: &str, limit: Duration) -> String {
        let start = Instant::now();
        loop {
            let o = self
                .command("scontrol")
                .args(["show", "job", id, "-o"])
                .output()
                .unwrap();
            let text = String::from_utf8_lossy(&o.stdout).into_owned();
            let state = text
                .split_whitespace()
                .find_map(|w| w.strip_prefix("JobState="))
                .unwrap_or("")
                .to_string();
            if !matches!(
                state.as_str(),
                "" | "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING"
            ) {
                return state;
            }
            assert!(
                start.elapsed() < limit,
                "job {id} still {state:?} after {limit:?}\n{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    /// The daemons' logs, for a failure's message.
    fn logs(&self) -> String {
        ["slurmctld.log", "slurmd.log"]
            .iter()
            .map(|f| {
                let text = std::fs::read_to_string(self.dir.path().join(f)).unwrap_or_default();
                let tail: Vec<&str> = text.lines().rev().take(15).collect();
                format!(
                    "--- {f}\n{}",
                    tail.into_iter().rev().collect::<Vec<_>>().join("\n")
                )
            })
            .collect()
    }
}

impl Drop for Slurm {
    fn drop(&mut self) {
        // Each daemon by its PID: SIGTERM, then SIGKILL if it has not stopped in 5 s.
        for (_, child) in self.daemons.iter_mut().rev() {
            let _ = Command::new("kill")
                .args(["-TERM", &child.id().to_string()])
                .status();
            let start = Instant::now();
            while child.try_wait().ok().flatten().is_none()
                && start.elapsed() < Duration::from_secs(5)
            {
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

#[cfg(unix)]
fn set_mode(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

fn hostname() -> String {
    let name = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    name.trim()
        .split('.')
        .next()
        .unwrap_or("localhost")
        .to_string()
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn wait_for(limit: Duration, what: &str, mut ready: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ready() {
        assert!(start.elapsed() < limit, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

#[test]
fn slurm_arrays_render_frames_and_a_poster_that_match_a_single_machine() {
    let programs = [
        "munged",
        "slurmctld",
        "slurmd",
        "sbatch",
        "scontrol",
        "sinfo",
    ];
    if !have(&programs, "the Slurm recipes") {
        return;
    }
    if !is_root() {
        let message = "the Slurm test starts slurmd, which needs root";
        assert!(std::env::var("CI").as_deref() != Ok("true"), "{message}");
        eprintln!("skipped: {message}");
        return;
    }
    let slurm = Slurm::start();
    let tmp = tempfile::tempdir().unwrap();
    let (gif, png) = single_machine(tmp.path());
    let submit = |script: &str, env: &[(&str, String)]| -> String {
        let o = slurm
            .command("bash")
            .arg(recipe(script))
            .current_dir(tmp.path())
            .env("NIMBUS", env!("CARGO_BIN_EXE_nimbus"))
            .env("SCENE", stratus())
            .env("FLAGS", FLAGS)
            .env("CPUS", "1")
            .envs(env.iter().map(|(k, v)| (*k, v)))
            .output()
            .unwrap();
        assert!(o.status.success(), "{script}: {}", stderr(&o));
        String::from_utf8_lossy(&o.stdout)
            .trim()
            .lines()
            .last()
            .unwrap_or("")
            .to_string()
    };
    let out_logs = || {
        entries(tmp.path())
            .into_iter()
            .filter(|e| e.ends_with(".out"))
            .map(|e| {
                format!(
                    "--- {e}\n{}",
                    std::fs::read_to_string(tmp.path().join(&e)).unwrap_or_default()
                )
            })
            .collect::<String>()
    };
    // The animation: 4 array tasks of `render --shard auto`, then `assemble`.
    let frames = tmp.path().join("frames");
    let job = submit(
        "slurm/submit-frames.sh",
        &[
            ("OUT", frames.display().to_string()),
            ("SHARDS", "4".into()),
        ],
    );
    let state = slurm.wait(&job, Duration::from_secs(240));
    assert_eq!(state, "COMPLETED", "{}{}", out_logs(), slurm.logs());
    assert_eq!(gif_frames(&frames.join("stratus.gif")), gif_frames(&gif));
    // The poster: 3 array tasks of `render --points-shard auto`, then `merge`.
    let poster = tmp.path().join("poster.png");
    let job = submit(
        "slurm/submit-poster.sh",
        &[
            ("FRAME", "2".into()),
            ("SHARDS", "3".into()),
            ("PARTS", tmp.path().join("parts").display().to_string()),
            ("POSTER", poster.display().to_string()),
        ],
    );
    let state = slurm.wait(&job, Duration::from_secs(240));
    assert_eq!(state, "COMPLETED", "{}{}", out_logs(), slurm.logs());
    assert!(std::fs::read(&poster).unwrap() == std::fs::read(&png).unwrap());
    assert_eq!(entries(&tmp.path().join("parts")).len(), 3);
}
