//! The paper's cases on the page: per scene its figures, its crack events
//! against the paper, its wings and its contact.

use std::fmt::Write as _;

use serde_json::Value;

use super::table::{Col, Fmt, escape, figure, kv_table, str_at, table};
use crate::report::format::int;

/// The scenes of the report, in order.
pub fn scenes(v: &Value) -> &[Value] {
    v.get("scenes").and_then(Value::as_array).map_or(&[], Vec::as_slice)
}

/// The steps at `key` of a scene, as a list for a caption.
fn steps(sc: &Value, key: &str) -> String {
    let list: Vec<String> =
        sc.get(key).and_then(Value::as_array).into_iter().flatten().filter_map(Value::as_i64).map(int).collect();
    list.join(", ")
}

pub fn section(s: &mut String, v: &Value) {
    *s += "<h2 id=\"scenes\">The paper's cases</h2>\n<p>The embedded scenes (<code>fdem scenes</code>), stepped with \
          the solver's own time step. The paper does not say what its step is in time or platen travel, so only \
          the order of events compares with its step windows; the wing angle compares with the maximum tangential \
          stress prediction for a closed sliding flaw. Stress and strain are compressive positive. The scenes run \
          side by side, each stepping on the cores the other leaves free, so a scene's wall time and \
          element-steps per second are its share of the machine, not a benchmark (the scenes bench in \
          <code>benches/</code> times each scene alone).</p>\n";
    for (i, sc) in scenes(v).iter().enumerate() {
        let base = format!("/scenes/{i}");
        let name = str_at(sc, "/name").unwrap_or("?");
        let fracture = sc.get("fracture").and_then(Value::as_bool).unwrap_or(false);
        let _ = writeln!(
            s,
            "<h3>{}</h3>\n<p>{} ({}).</p>",
            escape(name),
            escape(str_at(sc, "/description").unwrap_or("")),
            escape(str_at(sc, "/note").unwrap_or(""))
        );
        *s += &kv_table(
            v,
            &base,
            &[
                Col("elements", "elements", Fmt::Int),
                Col("interfaces", "interfaces", Fmt::Int),
                Col("flaw interfaces", "flaw_interfaces", Fmt::Int),
                Col("steps", "steps", Fmt::Int),
                Col("time step dt, s", "dt", Fmt::Num(4)),
                Col("computed limit, s", "dt_limit", Fmt::Num(4)),
                Col("tensile breaks", "breaks_tension", Fmt::Int),
                Col("shear breaks", "breaks_shear", Fmt::Int),
                Col("peak platen stress, kPa", "peak_stress_kpa", Fmt::Num(4)),
                Col("at step", "peak_step", Fmt::Int),
                Col("wall time, s", "wall_seconds", Fmt::Num(3)),
                Col("element-steps per second", "element_steps_per_second", Fmt::Num(3)),
            ],
        );
        let figures = |key: &str| str_at(sc, &format!("/figures/{key}"));
        if fracture {
            *s += "<h4>Crack events against the paper</h4>\n";
            *s += &table(
                v,
                &format!("{base}/events"),
                &[
                    Col("quantity", "quantity", Fmt::Text),
                    Col("this code", "value", Fmt::Num(4)),
                    Col("unit", "unit", Fmt::Text),
                    Col("detail", "detail", Fmt::Text),
                    Col("paper or prediction", "paper", Fmt::Text),
                    Col("agrees", "agrees", Fmt::Text),
                ],
            );
            if sc.get("wings").and_then(Value::as_array).is_some_and(|w| !w.is_empty()) {
                *s += &table(
                    v,
                    &format!("{base}/wings"),
                    &[
                        Col("flaw", "flaw", Fmt::Int),
                        Col("tip", "end", Fmt::Text),
                        Col("wing angle, deg", "angle_deg", Fmt::Num(3)),
                        Col("at step", "angle_step", Fmt::Int),
                        Col("MTS prediction, deg", "mts_prediction_deg", Fmt::Num(3)),
                        Col("difference, deg", "difference_deg", Fmt::Num(3)),
                        Col("path interfaces", "path_interfaces", Fmt::Int),
                        Col("length, m", "length_m", Fmt::Num(3)),
                        Col("end orientation, deg from x", "end_orientation_deg", Fmt::Num(4)),
                        Col("at step (flaw's length reached)", "end_step", Fmt::Int),
                    ],
                );
            }
            figure(
                s,
                figures("cracks"),
                &format!("{name} crack pattern"),
                &format!(
                    "Crack pattern at steps {} on the undeformed mesh: broken in tension red, in shear blue, flaw faces \
                     black; each panel counts the broken end springs (T tension, S shear).",
                    steps(sc, "crack_steps")
                ),
            );
        }
        figure(
            s,
            figures("fields"),
            &format!("{name} horizontal displacement"),
            &format!(
                "Horizontal displacement u_x at steps {} (the paper's figure steps, then the last), on the deformed mesh \
                 magnified as printed; blue negative, red positive, each panel on its own symmetric scale.",
                steps(sc, "field_steps")
            ),
        );
        figure(
            s,
            figures("stress_strain"),
            &format!("{name} stress against strain"),
            "Platen stress against axial strain; crosses mark the breaks (at the load each break recorded).",
        );
        if fracture {
            figure(
                s,
                figures("breaks"),
                &format!("{name} cumulative breaks"),
                "Cumulative count of broken springs against step, with the paper's step marks dashed.",
            );
        }
        if sc.get("contact").is_some_and(|c| !c.is_null()) {
            *s += "<h4>Contact</h4>\n";
            *s += &kv_table(
                v,
                &format!("{base}/contact"),
                &[
                    Col("active contact faces", "active_faces", Fmt::Int),
                    Col("candidate face pairs", "candidate_pairs", Fmt::Int),
                    Col("contacts in the last step", "contacts_last_step", Fmt::Int),
                    Col("most contacts in a recorded step", "max_contacts", Fmt::Int),
                    Col("broad-phase builds", "broad_phase_builds", Fmt::Int),
                    Col("friction work, J", "friction_work_joules", Fmt::Num(4)),
                ],
            );
        }
    }
}
