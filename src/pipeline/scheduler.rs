//! `--shard auto` (and `--points-shard auto`): which shard this process is, from the variables a
//! scheduler exports to each of its tasks.
//!
//! - Slurm job arrays: N = `SLURM_ARRAY_TASK_COUNT`, I = (`SLURM_ARRAY_TASK_ID` −
//!   `SLURM_ARRAY_TASK_MIN`) / `SLURM_ARRAY_TASK_STEP` + 1, for any index base and step. An index
//!   list (`--array=1,3,7`) is refused: Slurm (22.05, checked by the integration test) exports
//!   the list's count, minimum and maximum and step 1 for any list, so the tasks cannot be told
//!   apart from a range with holes: (MAX − MIN) / STEP + 1 is then not COUNT.
//! - Kubernetes indexed Jobs: I = `JOB_COMPLETION_INDEX` + 1 (it is 0-based); Kubernetes does not
//!   export the completion count, so N comes from `--shards N`.
//! - GNU parallel: I = `PARALLEL_SEQ` (1-based), N from `--shards N`.
//!
//! When several schedulers' variables are set (a parallel run inside a Slurm task) they must
//! agree, and `--shards` must agree with Slurm's count.

use crate::{Error, Result, Setting};

/// The variables `auto` reads, for messages.
pub const SCHEDULER_VARIABLES: &str = "SLURM_ARRAY_TASK_ID (a Slurm job array), \
     JOB_COMPLETION_INDEX (a Kubernetes indexed Job) or PARALLEL_SEQ (GNU parallel)";

/// Parses `I/N` (1 <= I <= N) for the setting `option`, or, for `auto`, reads the shard from
/// the scheduler's variables through `var`; `shards` is `--shards N`, which only `auto` takes.
///
/// # Errors
/// [`crate::Failure::Option`] naming `option`: a malformed value, `--shards` without `auto`,
/// no scheduler's variables, variables that disagree, or a Slurm array that is not a range.
pub fn resolve_shard(
    spec: &str,
    shards: Option<usize>,
    option: Setting,
    var: &dyn Fn(&str) -> Option<String>,
) -> Result<(usize, usize)> {
    let fail = |message: String| Error::Base(crate::Failure::Option { option, message });
    if spec.trim() != "auto" {
        if shards.is_some() {
            return Err(fail(format!(
                "{spec} is given: --shards N goes with `auto` only (it gives N to Kubernetes \
                 and GNU parallel tasks)"
            )));
        }
        return super::farm::parse_share(spec, option);
    }
    if shards == Some(0) {
        return Err(fail("auto: --shards must be at least 1".into()));
    }
    let mut found: Vec<(&str, (usize, usize))> = Vec::new();
    if let Some(id) = var("SLURM_ARRAY_TASK_ID") {
        let shard = slurm(&id, var).map_err(|m| fail(format!("auto: {m}")))?;
        if let Some(n) = shards
            && n != shard.1
        {
            return Err(fail(format!(
                "auto: --shards {n} disagrees with SLURM_ARRAY_TASK_COUNT={}",
                shard.1
            )));
        }
        found.push(("SLURM_ARRAY_TASK_ID", shard));
    }
    for (name, base, what) in [
        (
            "JOB_COMPLETION_INDEX",
            0,
            "a Kubernetes indexed Job; Kubernetes does not export the number of completions: give --shards N, the Job's spec.completions",
        ),
        (
            "PARALLEL_SEQ",
            1,
            "GNU parallel; parallel does not export the number of jobs: give --shards N, the number of inputs",
        ),
    ] {
        let Some(value) = var(name) else { continue };
        let index: usize = value
            .trim()
            .parse()
            .map_err(|_| fail(format!("auto: {name}={value} is not a whole number")))?;
        let n = shards
            .or(found.first().map(|f| f.1.1))
            .ok_or_else(|| fail(format!("auto: {name}={value} is set ({what})")))?;
        if index < base || index - base >= n {
            return Err(fail(format!(
                "auto: {name}={value} is out of range for {n} shards ({name} runs from {base} \
                 to {})",
                n - 1 + base
            )));
        }
        found.push((name, (index - base + 1, n)));
    }
    match found.as_slice() {
        [] => Err(fail(format!(
            "auto found none of the scheduler variables {SCHEDULER_VARIABLES}; outside a \
             scheduler give --shard I/N"
        ))),
        [(_, first), rest @ ..] => {
            if let Some((other, s)) = rest.iter().find(|(_, s)| s != first) {
                return Err(fail(format!(
                    "auto: the scheduler variables disagree: {} gives shard {}/{}, {other} \
                     gives {}/{}; give --shard I/N",
                    found[0].0, first.0, first.1, s.0, s.1
                )));
            }
            Ok(*first)
        }
    }
}

/// A Slurm array task's shard from its variables, or why it has none.
fn slurm(id: &str, var: &dyn Fn(&str) -> Option<String>) -> Result<(usize, usize), String> {
    let number = |name: &str| -> Result<i64, String> {
        let v = var(name).ok_or_else(|| {
            format!(
                "{name} is not set, though SLURM_ARRAY_TASK_ID={id} is (Slurm sets both in a \
                 job array's tasks)"
            )
        })?;
        v.trim()
            .parse()
            .map_err(|_| format!("{name}={v} is not a whole number"))
    };
    let task = number("SLURM_ARRAY_TASK_ID")?;
    let count = number("SLURM_ARRAY_TASK_COUNT")?;
    let (min, max, step) = (
        number("SLURM_ARRAY_TASK_MIN")?,
        number("SLURM_ARRAY_TASK_MAX")?,
        number("SLURM_ARRAY_TASK_STEP")?,
    );
    if count < 1 || step < 1 || max < min {
        return Err(format!(
            "the Slurm array's variables make no range: SLURM_ARRAY_TASK_COUNT={count}, \
             SLURM_ARRAY_TASK_MIN={min}, SLURM_ARRAY_TASK_MAX={max}, SLURM_ARRAY_TASK_STEP={step}"
        ));
    }
    let spans = (max - min) / step + 1;
    if spans != count || (max - min) % step != 0 {
        return Err(format!(
            "the Slurm array is not an arithmetic range: it has SLURM_ARRAY_TASK_COUNT={count} \
             tasks, but SLURM_ARRAY_TASK_MIN={min} to SLURM_ARRAY_TASK_MAX={max} in steps of \
             SLURM_ARRAY_TASK_STEP={step} spans {spans} indices. An index list such as \
             --array=1,3,7 does this (Slurm exports step 1 for any list): submit the array as \
             a range, --array=A-B or --array=A-B:S"
        ));
    }
    if task < min || task > max || (task - min) % step != 0 {
        return Err(format!(
            "SLURM_ARRAY_TASK_ID={task} is not on the array's range {min}-{max}:{step}"
        ));
    }
    Ok((((task - min) / step + 1) as usize, count as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let pairs: Vec<(String, String)> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| pairs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone())
    }

    fn slurm_env(
        id: &str,
        count: &str,
        min: &str,
        max: &str,
        step: &str,
    ) -> Vec<(&'static str, String)> {
        vec![
            ("SLURM_ARRAY_TASK_ID", id.into()),
            ("SLURM_ARRAY_TASK_COUNT", count.into()),
            ("SLURM_ARRAY_TASK_MIN", min.into()),
            ("SLURM_ARRAY_TASK_MAX", max.into()),
            ("SLURM_ARRAY_TASK_STEP", step.into()),
        ]
    }

    fn auto(vars: &[(&str, String)], shards: Option<usize>) -> Result<(usize, usize)> {
        let pairs: Vec<(&str, &str)> = vars.iter().map(|(k, v)| (*k, v.as_str())).collect();
        resolve_shard("auto", shards, Setting::Shard, &env(&pairs))
    }

    #[test]
    fn slurm_arrays_of_any_base_and_step_give_their_shard() {
        // --array=1-4, --array=0-2, --array=5-11:3 (the variables Slurm 22.05 exports).
        assert_eq!(
            auto(&slurm_env("3", "4", "1", "4", "1"), None).unwrap(),
            (3, 4)
        );
        assert_eq!(
            auto(&slurm_env("0", "3", "0", "2", "1"), None).unwrap(),
            (1, 3)
        );
        assert_eq!(
            auto(&slurm_env("8", "3", "5", "11", "3"), None).unwrap(),
            (2, 3)
        );
        assert_eq!(
            auto(&slurm_env("11", "3", "5", "11", "3"), Some(3)).unwrap(),
            (3, 3)
        );
        // --array=1,3,7 and --array=2,4,6: Slurm exports step 1 for a list.
        for list in [
            slurm_env("3", "3", "1", "7", "1"),
            slurm_env("4", "3", "2", "6", "1"),
        ] {
            let e = auto(&list, None).unwrap_err().to_string();
            assert!(
                e.contains("not an arithmetic range") && e.contains("--array=1,3,7"),
                "{e}"
            );
            assert_eq!(e.split_whitespace().next(), Some("shard"), "{e}");
        }
        let e = auto(&slurm_env("3", "4", "1", "4", "1"), Some(5))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--shards 5 disagrees with SLURM_ARRAY_TASK_COUNT=4"),
            "{e}"
        );
        let mut partial = slurm_env("3", "4", "1", "4", "1");
        partial.remove(4);
        let e = auto(&partial, None).unwrap_err().to_string();
        assert!(e.contains("SLURM_ARRAY_TASK_STEP is not set"), "{e}");
    }

    #[test]
    fn kubernetes_and_parallel_need_shards_and_everything_must_agree() {
        let k8s = [("JOB_COMPLETION_INDEX", "2".to_string())];
        assert_eq!(auto(&k8s, Some(4)).unwrap(), (3, 4));
        let e = auto(&k8s, None).unwrap_err().to_string();
        assert!(
            e.contains("JOB_COMPLETION_INDEX=2") && e.contains("--shards N"),
            "{e}"
        );
        let e = auto(&k8s, Some(2)).unwrap_err().to_string();
        assert!(e.contains("out of range for 2 shards"), "{e}");
        let par = [("PARALLEL_SEQ", "4".to_string())];
        assert_eq!(auto(&par, Some(4)).unwrap(), (4, 4));
        assert!(auto(&par, Some(3)).is_err());
        assert!(auto(&[("PARALLEL_SEQ", "0".to_string())], Some(3)).is_err());
        // Nothing set: the message names every variable it reads.
        let e = auto(&[], Some(4)).unwrap_err().to_string();
        for v in [
            "SLURM_ARRAY_TASK_ID",
            "JOB_COMPLETION_INDEX",
            "PARALLEL_SEQ",
        ] {
            assert!(e.contains(v), "{e}");
        }
        // GNU parallel inside a Slurm task: they agree, or the shard is refused.
        let mut both = slurm_env("2", "4", "1", "4", "1");
        both.push(("PARALLEL_SEQ", "2".into()));
        assert_eq!(auto(&both, None).unwrap(), (2, 4));
        both[5].1 = "3".into();
        let e = auto(&both, None).unwrap_err().to_string();
        assert!(e.contains("disagree") && e.contains("PARALLEL_SEQ"), "{e}");
        // --shards is for `auto` only; an explicit shard is parsed as before.
        let none = env(&[]);
        assert_eq!(
            resolve_shard("2/3", None, Setting::Shard, &none).unwrap(),
            (2, 3)
        );
        assert!(resolve_shard("2/3", Some(3), Setting::Shard, &none).is_err());
    }
}
