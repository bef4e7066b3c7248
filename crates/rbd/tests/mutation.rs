//! Seeded URDF mutation test: byte flips, truncation, element deletion and duplication,
//! extreme numbers (1e300, 1e-320, NaN, inf, -0, …), markup (DOCTYPE with internal subsets,
//! comments, processing instructions, CDATA, entity declarations and references, NUL) and deep
//! nesting (also behind a DOCTYPE, comment, PI or CDATA that could hide it from a hand-written
//! scan), applied to the committed URDFs (tests/data and models/). Asserts that loading never
//! panics, aborts or hangs, and that every model that loads gives finite results (or a typed
//! error) on a few states. The mutations run on threads with a 2 MB stack: a recursion the depth
//! check missed overflows it and aborts the test binary (a failure, not hidden by a big stack).
//!
//! Budget: `RBD_MUTATIONS` inputs (default 20,000), in parallel on the available cores; the
//! seed is `RBD_MUTATION_SEED` (default fixed), so a failure is reproducible from its index.
//! Longer runs: the `cargo fuzz` target in `fuzz/` (nightly only).

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rbd::limits::MAX_URDF_DEPTH;
use rbd::{FrameId, LoadOptions, Model, RbdError, Workspace};

const BASES: [&str; 9] = [
    "tests/data/allegro_left_hand.urdf",
    "tests/data/baxter.urdf",
    "tests/data/double_pendulum.urdf",
    "tests/data/lwr4plus_raw.urdf",
    "tests/data/panda.urdf",
    "tests/data/two_arm_torso.urdf",
    "tests/data/ur5_robot.urdf",
    "tests/data/xarm7.urdf",
    "models/lwr4plus.urdf",
];

const EXTREMES: [&str; 22] = [
    "1e300", "-1e300", "1e-320", "-1e-320", "NaN", "nan", "inf", "-inf", "-0", "0", "1e160", "1.8e308",
    "1.7e308", "1e155", "1e-300", "1e6", "1e9", "1e12", "-1", "1e400", "4.9e-324", "",
];

/// Markup inserted at random places: DOCTYPEs (with internal subsets that fooled the old scan),
/// comments, processing instructions, CDATA, entities, NUL, and their broken halves.
const MARKUP: [&str; 24] = [
    "<!DOCTYPE robot [ <!-- [ --> ]>",
    "<!DOCTYPE robot [ <!ENTITY e \"<a>\"> ]>",
    "<!DOCTYPE robot [ <?x [ ?> ]>",
    "<!DOCTYPE robot>",
    "<!ENTITY e \"x\">",
    "<!-- x -->",
    "<!-- [ ' \" -->",
    "<!-- -- -->",
    "<?pi [ ?>",
    "<?pi ? > ?>",
    "<?xml version=\"1.0\"?>",
    "<![CDATA[ <a> ]]>",
    "<![CDATA[ ]] > ]]>",
    "&amp;",
    "&e;",
    "&#0;",
    "&#x41;",
    "\0",
    "]]>",
    "-->",
    "<!--",
    "<?",
    "<![",
    "]>",
];

/// Prefixes that a hand-written depth scan could be fooled by (then followed by deep nesting).
const HIDERS: [&str; 6] = [
    "<!DOCTYPE robot [ <!-- [ --> ]>",
    "<!DOCTYPE robot [ <?x [ ?> ]>",
    "<!DOCTYPE robot [ <!ENTITY e '\"]'> ]>",
    "<!-- [ ' \" -->",
    "<?x [ ?>",
    "<![CDATA[ ' ]]>",
];

/// Remove comments and the elements that carry no dynamics (`<visual>`, `<collision>`, …), so
/// that most of the budget goes to the parts the loader validates.
fn strip(s: &str) -> String {
    let mut out = s.to_owned();
    while let Some(a) = out.find("<!--") {
        let b = out[a..].find("-->").map_or(out.len(), |b| a + b + 3);
        out.replace_range(a..b, "");
    }
    for tag in ["visual", "collision", "gazebo", "transmission", "material"] {
        let open = format!("<{tag}");
        let close = format!("</{tag}>");
        let mut from = 0;
        while let Some(p) = out[from..].find(&open) {
            let a = from + p;
            let next = out.as_bytes().get(a + open.len()).copied().unwrap_or(b'>');
            if !matches!(next, b' ' | b'>' | b'/' | b'\n' | b'\t') {
                from = a + 1;
                continue;
            }
            let gt = out[a..].find('>').map_or(out.len(), |g| a + g);
            let b = if out.as_bytes()[gt - 1] == b'/' {
                gt + 1
            } else {
                out[a..].find(&close).map_or(out.len(), |c| a + c + close.len())
            };
            out.replace_range(a..b, "");
            from = a;
        }
    }
    out
}

/// Byte range of a random element `<name …>…</name>` or `<name …/>`, if one is found.
fn random_element(b: &[u8], rng: &mut ChaCha8Rng) -> Option<(usize, usize)> {
    let starts: Vec<usize> =
        (0..b.len()).filter(|&i| b[i] == b'<' && b.get(i + 1).is_some_and(u8::is_ascii_alphabetic)).collect();
    if starts.is_empty() {
        return None;
    }
    let a = starts[rng.random_range(0..starts.len())];
    let name_end =
        (a + 1..b.len()).find(|&i| !(b[i].is_ascii_alphanumeric() || b[i] == b'_')).unwrap_or(b.len());
    let name = &b[a + 1..name_end];
    let gt = (a..b.len()).find(|&i| b[i] == b'>')?;
    if b[gt - 1] == b'/' {
        return Some((a, gt + 1));
    }
    let close = [b"</".as_slice(), name, b">"].concat();
    let c = b[gt..].windows(close.len()).position(|w| w == close.as_slice())?;
    Some((a, gt + c + close.len()))
}

/// Byte ranges of the numbers in attribute values.
fn numbers(b: &[u8]) -> Vec<(usize, usize)> {
    let num = |c: u8| c.is_ascii_digit() || matches!(c, b'.' | b'e' | b'E' | b'-' | b'+');
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() && (i == 0 || matches!(b[i - 1], b'"' | b' ' | b'-' | b'\'')) {
            let a = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut j = i;
            while j < b.len() && num(b[j]) {
                j += 1;
            }
            out.push((a, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// One mutation of `text`; returns the mutated text and whether it nests deeper than the limit
/// outside of comments for sure (then the only acceptable results are `UrdfTooDeep` and, when a DOCTYPE
/// was put before it, `UrdfDoctype`).
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> (String, bool) {
    let mut b = text.as_bytes().to_vec();
    let mut too_deep = false;
    let rounds = rng.random_range(1..=3);
    for round in 0..rounds {
        if b.is_empty() {
            break;
        }
        // deep nesting only on the intact base, as the one mutation: then its result is certain
        let kind = rng.random_range(0..110);
        if kind >= 100 && round > 0 {
            continue;
        }
        match kind {
            // byte flips: a random byte, or a structural character
            0..=19 => {
                for _ in 0..rng.random_range(1..=4) {
                    let i = rng.random_range(0..b.len());
                    const SPECIAL: &[u8] = b"<>/\"'=-.e0123456789 \n&;!?[]";
                    b[i] = if rng.random_bool(0.5) {
                        rng.random()
                    } else {
                        SPECIAL[rng.random_range(0..SPECIAL.len())]
                    };
                }
            }
            // truncation
            20..=29 => b.truncate(rng.random_range(0..b.len())),
            // element deletion
            30..=44 => {
                if let Some((x, y)) = random_element(&b, rng) {
                    b.drain(x..y);
                }
            }
            // element duplication (next to itself)
            45..=54 => {
                if let Some((x, y)) = random_element(&b, rng) {
                    let dup = b[x..y].to_vec();
                    b.splice(y..y, dup);
                }
            }
            // extreme numbers
            55..=89 => {
                let nums = numbers(&b);
                if !nums.is_empty() {
                    let (x, y) = nums[rng.random_range(0..nums.len())];
                    let v = EXTREMES[rng.random_range(0..EXTREMES.len())];
                    b.splice(x..y, v.bytes());
                }
            }
            // markup: before a random '<' (between elements) or at a random byte
            90..=99 => {
                let m = MARKUP[rng.random_range(0..MARKUP.len())];
                let at = if rng.random_bool(0.7) {
                    let lts: Vec<usize> = (0..b.len()).filter(|&i| b[i] == b'<').collect();
                    if lts.is_empty() { 0 } else { lts[rng.random_range(0..lts.len())] }
                } else {
                    rng.random_range(0..=b.len())
                };
                b.splice(at..at, m.bytes());
            }
            // deep nesting right after the root's start tag (never inside a comment), sometimes
            // behind markup that could hide it from a hand-written scan
            _ => {
                let k =
                    [10, 100, MAX_URDF_DEPTH - 8, MAX_URDF_DEPTH + 1, 1000, 20_000][rng.random_range(0..6)];
                if let Some(p) = b.windows(6).position(|w| w == b"<robot")
                    && let Some(gt) = b[p..].iter().position(|&c| c == b'>')
                {
                    let at = p + gt + 1;
                    let mut ins = "<foo>".repeat(k).into_bytes();
                    ins.extend("</foo>".repeat(k).bytes());
                    b.splice(at..at, ins);
                    if rng.random_bool(0.4) {
                        let h = HIDERS[rng.random_range(0..HIDERS.len())];
                        // a DOCTYPE before the root, the others right before the nesting
                        let at = if h.starts_with("<!DOCTYPE") { p } else { at };
                        b.splice(at..at, h.bytes());
                    }
                    too_deep |= k > MAX_URDF_DEPTH;
                }
                break;
            }
        }
    }
    (String::from_utf8_lossy(&b).into_owned(), too_deep)
}

/// Every algorithm on a few states: each result finite or a typed error.
fn exercise(model: &Model, rng: &mut ChaCha8Rng) -> Result<(), String> {
    let Ok(mut ws) = Workspace::try_new(model) else { return Ok(()) };
    let n = model.nv();
    let tool = FrameId(model.frames().len() - 1);
    fn finite(what: &str, v: &mut dyn Iterator<Item = f64>) -> Result<(), String> {
        for x in v {
            if !x.is_finite() {
                return Err(format!("{what}: Ok with non-finite {x}"));
            }
        }
        Ok(())
    }
    for k in 0..3 {
        let mut rand =
            |s: f64| DVector::from_fn(n, |_, _| if k == 0 { 0.0 } else { rng.random_range(-s..s) });
        let (q, qd, qdd, tau) = (rand(2.0), rand(3.0), rand(10.0), rand(50.0));
        if let Ok(v) = rbd::rnea(model, &mut ws, &q, &qd, &qdd) {
            finite("rnea", &mut v.iter().copied())?;
        }
        if let Ok(v) = rbd::aba(model, &mut ws, &q, &qd, &tau) {
            finite("aba", &mut v.iter().copied())?;
        }
        if let Ok(v) = rbd::crba(model, &mut ws, &q) {
            finite("crba", &mut v.iter().copied())?;
        }
        if let Ok(v) = rbd::coriolis_matrix(model, &mut ws, &q, &qd) {
            finite("coriolis", &mut v.iter().copied())?;
        }
        if let Ok(v) = rbd::nonlinear_effects(model, &mut ws, &q, &qd) {
            finite("nle", &mut v.iter().copied())?;
        }
        if let Ok(v) = rbd::generalized_gravity(model, &mut ws, &q) {
            finite("gravity", &mut v.iter().copied())?;
        }
        if let Ok(v) = rbd::cholesky::forward_dynamics(model, &mut ws, &q, &qd, &tau) {
            finite("forward dynamics", &mut v.iter().copied())?;
        }
        if let Ok(v) = rbd::mass_matrix_inverse(model, &mut ws, &q) {
            finite("M⁻¹", &mut v.iter().copied())?;
        }
        if let (Ok(t), Ok(v)) =
            (rbd::kinetic_energy(model, &mut ws, &q, &qd), rbd::potential_energy(model, &mut ws, &q))
        {
            finite("energies", &mut [t, v].into_iter())?;
        }
        if let Ok(m) = rbd::frame_motion(model, &mut ws, &q, &qd, tool) {
            finite("frame_motion", &mut m.jdot_qd.iter().chain(m.velocity.lin.iter()).copied())?;
        }
        if rbd::compute_all_terms(model, &mut ws, &q, &qd).is_ok() {
            finite("compute_all_terms M", &mut ws.mass_matrix().iter().copied())?;
            finite("compute_all_terms nle", &mut ws.nonlinear_effects().iter().copied())?;
        }
    }
    Ok(())
}

#[test]
fn mutated_urdfs_never_panic_and_never_give_non_finite_results() {
    let budget: usize = std::env::var("RBD_MUTATIONS").ok().and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let seed: u64 =
        std::env::var("RBD_MUTATION_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x5eed_0012);
    let mut bases: Vec<String> = Vec::new();
    for p in BASES {
        let s = std::fs::read_to_string(common::repo(p)).unwrap();
        bases.push(strip(&s));
        bases.push(strip(&s));
        bases.push(s);
    }
    // stripping keeps the dynamics: each base loads exactly as the file does (lwr4plus_raw is
    // the vendor file with a non-PSD inertia, an error either way)
    let opts = LoadOptions { strict: false, mimic_as_independent: true };
    for b in bases.chunks(3) {
        let load = |s: &str| Model::from_urdf_str_with(s, opts).map(|m| m.nv()).map_err(|e| e.to_string());
        assert_eq!(load(&b[0]), load(&b[2]));
    }
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(4);
    let start = Instant::now();
    let (bases, next) = (&bases, std::sync::atomic::AtomicUsize::new(0));
    let results: Vec<(usize, usize, Vec<String>)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                // 2 MB: where 4,000 levels of recursion overflow (explicit, not RUST_MIN_STACK's)
                std::thread::Builder::new()
                    .stack_size(2 << 20)
                    .spawn_scoped(s, || {
                        let (mut ok, mut err, mut failures) = (0, 0, Vec::new());
                        loop {
                            let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                            if i >= budget {
                                break;
                            }
                            let mut rng = ChaCha8Rng::seed_from_u64(
                                seed ^ (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
                            );
                            let base = &bases[rng.random_range(0..bases.len())];
                            let (text, too_deep) = mutate(base, &mut rng);
                            let opts = LoadOptions {
                                strict: rng.random_bool(0.2),
                                mimic_as_independent: rng.random_bool(0.8),
                            };
                            let outcome =
                                catch_unwind(AssertUnwindSafe(|| {
                                    match Model::from_urdf_str_with(&text, opts) {
                                        Ok(_) if too_deep => Err("nesting over the limit loaded".to_owned()),
                                        Err(e)
                                            if too_deep
                                                && !matches!(
                                                    e,
                                                    RbdError::UrdfTooDeep { .. }
                                                        | RbdError::UrdfDoctype { .. }
                                                ) =>
                                        {
                                            Err(format!("nesting over the limit gave {e:?}"))
                                        }
                                        Ok(model) => exercise(&model, &mut rng).map(|()| true),
                                        Err(_) => Ok(false),
                                    }
                                }));
                            match outcome {
                                Ok(Ok(true)) => ok += 1,
                                Ok(Ok(false)) => err += 1,
                                Ok(Err(msg)) => failures.push(format!("input {i}: {msg}")),
                                Err(_) => failures.push(format!("input {i}: panicked")),
                            }
                        }
                        (ok, err, failures)
                    })
                    .unwrap()
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let ok: usize = results.iter().map(|r| r.0).sum();
    let err: usize = results.iter().map(|r| r.1).sum();
    let failures: Vec<&String> = results.iter().flat_map(|r| &r.2).collect();
    eprintln!(
        "{budget} mutated URDFs on {threads} threads in {:.1?}: {ok} loaded and gave finite results, {err} typed errors",
        start.elapsed()
    );
    assert!(
        failures.is_empty(),
        "{} failures (seed {seed}), first: {:?}",
        failures.len(),
        &failures[..failures.len().min(10)]
    );
    assert!(ok > budget / 20 && err > budget / 20, "mutations too mild or too harsh: {ok} ok, {err} errors");
}
