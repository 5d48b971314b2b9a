//! The few lines `experiment` and `merge` print when a result set is written.

use smoothpath::experiment::ExperimentMeta;

/// What `experiment` and `merge` print: a few lines a person reads at a glance — the
/// setup, success, physics contacts and clearance, the safety verdict against D_s — and
/// where the full tables are (they are not printed: 200 trials make ≈ 650 lines).
pub(super) fn summary_text(
    meta: &ExperimentMeta,
    w: &smoothpath::experiment::Written,
    out: &std::path::Path,
) -> String {
    use smoothpath::human::{fixed, mm};
    let s = &w.summary;
    let controller = meta.setup.as_ref().map(|s| s.controller.controller);
    let steering = controller.map_or("?".into(), |c| c.steering.to_string());
    let heading = controller.map_or("?".into(), |c| c.heading.to_string());
    let pipeline = match &w.comparison {
        Some((rows, d, _)) if rows.len() > 1 => {
            format!("safety pipeline, D_s {} mm, beside the paper's", mm(*d))
        }
        Some((_, d, _)) => format!("safety pipeline, D_s {} mm", mm(*d)),
        None => "paper pipeline".to_string(),
    };
    let pct = |k: usize, n: usize| 100.0 * k as f64 / n.max(1) as f64;
    let mut text = format!(
        "{}: {} trials ({pipeline}; controller {}, heading {})\n",
        meta.world, s.trials, steering, heading,
    );
    text.push_str(&format!(
        "  planned {} ({:.1} %), collision-free on the planning grid {}, repaired {}; smoothed ÷ raw length {}\n",
        s.planned,
        pct(s.planned, s.trials),
        s.collision_free,
        s.repaired,
        fixed(s.mean_ratio, 3)
    ));
    if let Some(st) = w.sim.iter().find(|st| st.path == "smoothed") {
        text.push_str(&format!(
            "  physics (smoothed paths): reached {} of {}, {} runs touched ({} contacts per run on average), least clearance {} mm, median {} mm\n",
            st.reached,
            st.runs,
            st.touched,
            fixed(st.mean_contacts, 2),
            mm(st.min_clearance_min),
            mm(st.min_clearance_median)
        ));
    }
    if let Some((rows, d, _)) = &w.comparison {
        text.push_str(&safety_lines(rows, *d));
    }
    text.push_str(&format!(
        "  tables: {} (Tables 2 and 3{}{}); figures figure3.png{}\n",
        out.join("tables.md").display(),
        if w.comparison.is_some() {
            ", the comparison"
        } else {
            ""
        },
        if w.sim.is_empty() { "" } else { ", physics" },
        if w.sim.is_empty() {
            ""
        } else {
            ", physics.png"
        }
    ));
    text
}

/// The safety verdict against D_s = `d` over the comparison `rows` (the paper's first
/// when it ran): accepted plans, contacts and the least clearance driven.
fn safety_lines(rows: &[smoothpath::experiment::PipelineStats], d: f64) -> String {
    use smoothpath::human::mm;
    let mut text = String::new();
    let safe = rows.last().expect("the safety row");
    let refused = safe.trials - safe.successes;
    let verdict = if safe.successes == 0 {
        format!("NO SAFE PATH in any of the {} trials", safe.trials)
    } else if safe.touched == 0 && safe.physics_clearance_min >= d {
        format!(
            "SAFE: all {} accepted plans kept D_s {} mm when driven (least {} mm, predicted for the controller ≥ {} mm, 0 contacts); NO SAFE PATH in {refused} trials",
            safe.successes,
            mm(d),
            mm(safe.physics_clearance_min),
            mm(safe.predicted_clearance_min),
        )
    } else {
        format!(
            "UNSAFE: of {} accepted plans, {} runs touched and the least clearance driven is {} mm < D_s {} mm; NO SAFE PATH in {refused} trials",
            safe.successes,
            safe.touched,
            mm(safe.physics_clearance_min),
            mm(d)
        )
    };
    text.push_str(&format!("  {verdict}\n"));
    if rows.len() > 1 {
        let paper = &rows[0];
        text.push_str(&format!(
            "  the paper's pipeline on the same trials: {} of {} runs touched, least clearance {} mm\n",
            paper.touched,
            paper.successes,
            mm(paper.physics_clearance_min)
        ));
    }
    text
}
