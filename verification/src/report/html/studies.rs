//! The study programs' results on the page: for each study found beside
//! it, its figure and its tables, built from its `.json` file (each row
//! names the file, `data-file`, and its pointer in it).

use std::fmt::Write as _;

use serde_json::Value;

use super::table::{Col, Fmt, escape, figure, figure_at, head, rows_table, td, tr};
use crate::report::format::{MISSING, int, num};
use crate::report::studies::{Kind, Studies, Study, mesh_groups};

/// The band of the fracture tests' angle checks, degrees.
const BAND: f64 = 15.0;

pub fn section(s: &mut String, studies: &Studies) {
    *s += "<h2 id=\"studies\">Mesh and loading-rate studies</h2>\n";
    if !studies.list.iter().any(|st| st.known.kind != Kind::Fracture) {
        *s += "<p class=\"note\">No study results were found beside the page (the <code>mesh-study</code> and \
              <code>rate-study</code> programs write them into <code>reports/</code>).</p>\n";
        return;
    }
    *s += "<p>The single-flaw case on many meshes and at several platen speeds, as the study programs last wrote \
          it into <code>reports/</code> (the report does not rerun them: each takes 8 to 21 minutes). SI units: \
          element sizes in m, loads in N (compressive), travel in m; angles in degrees, initiation from the flaw \
          plane (maximum tangential stress: 70.5), end orientation from horizontal (loading axis: 90) when the \
          wing reaches the flaw's length.</p>\n";
    let mesh_studies = studies.list.iter().filter(|st| st.known.kind == Kind::Mesh).count();
    if mesh_studies > 0 {
        figure(
            s,
            studies.figure.as_deref(),
            "wing-onset load, peak load and initiation angles against element size",
            "Every run of the mesh studies against its element size: the platen load at wing onset (left), the \
             peak platen load (middle; a run capped while still loading, whose load never fell to half its \
             peak, is left out) and the wings' initiation angles (right, the maximum tangential stress \
             prediction dashed with its band of 15 degrees either side).",
        );
    }
    for st in studies.list.iter().filter(|st| st.known.kind != Kind::Fracture) {
        study_head(s, st);
        match st.known.kind {
            Kind::Mesh => mesh(s, st),
            Kind::Rate => rate(s, st),
            Kind::Fracture => {}
        }
    }
}

/// A study's heading and the command and files it comes from.
fn study_head(s: &mut String, st: &Study) {
    let name = st.known.name;
    let _ = writeln!(s, "<h3 id=\"{name}\">{}</h3>", escape(st.known.title));
    let link = |f: String| format!("<a href=\"{f}\">{f}</a>");
    let mut files = link(st.known.json_path());
    if st.markdown {
        let _ = write!(files, ", {}", link(st.known.md_path()));
    }
    let _ = writeln!(s, "<p>Written by <code>{}</code> ({files}).</p>", escape(st.known.command));
}

/// The fracture convergence suite: each case's runs on every mesh level
/// under both interface laws, and the fitted trends.
pub fn fracture_section(s: &mut String, studies: &Studies) {
    *s += "<h2 id=\"fracture\">Fracture convergence</h2>\n";
    let found: Vec<&Study> = studies.list.iter().filter(|st| st.known.kind == Kind::Fracture).collect();
    if found.is_empty() {
        *s += "<p class=\"note\">No fracture study results were found beside the page (the \
              <code>fracture-study</code> program writes them into <code>reports/</code>).</p>\n";
        return;
    }
    *s += "<p>Cases whose fracture load has a value the mesh should converge to, each on several mesh levels under \
          the softening interface law (springs that absorb a fracture energy G per unit crack area as they break) \
          and under the seed's brittle springs, as <code>fracture-study</code> last wrote them into \
          <code>reports/</code>. SI units: lengths in m, loads in N, energies in J; an error is the peak load over \
          the reference load, minus one.</p>\n";
    for st in found {
        study_head(s, st);
        fracture(s, st);
    }
}

fn fracture(s: &mut String, st: &Study) {
    if st.json.get("case").and_then(Value::as_str) == Some("beam") {
        return beam(s, st);
    }
    let (file, json) = (st.known.json_path(), &st.json);
    if st.figure {
        let brittle = json
            .get("runs")
            .and_then(Value::as_array)
            .is_some_and(|r| r.iter().any(|run| run.get("law_name").and_then(Value::as_str) == Some("brittle")));
        figure_at(
            s,
            &st.known.figure_path(),
            "peak load over the LEFM critical load against element size, and the load curves",
            &format!(
                "Left: the peak force across the crack's line over the LEFM critical load against the element edge \
                 on the crack's line, {}; the grey lines are 10% either side. Right: the platen load against its \
                 travel under the softening law on every level, with each crack length's critical load in black \
                 (the platen's peak overshoots the force across the line once the crack runs).",
                if brittle {
                    "the softening law in thick lines, the brittle law in thin ones"
                } else {
                    "the softening law alone"
                }
            ),
        );
    }
    let _ = writeln!(
        s,
        "<p>A 50 x 100 mm plate, 0.1 m thick, plane strain (E = 20 GPa, nu = 0.25), with a central crack of \
         half-length a, pulled apart by a frictionless top platen over a roller bottom edge; tensile strength \
         1 MPa, G_I = {} J/m^2, so that l_ch = E' G_I / T^2 = {} m. The mesh meshes the crack's line on to the \
         plate's edges, so the crack can run straight; the reference is Griffith's load with Tada's width factor, \
         sqrt(E' G_I / (pi a)) W t / F(2a/W), and, for the softening law, the peak load P_coh of the same plate \
         with a continuum crack carrying the law's linear cohesive zone (scikit-fem, \
         references/griffith_cohesive.py), which lies below P_c because l_ch / a is not zero: the limit the law \
         should converge to. Each run goes on until the plate is split. The load compared is \
         the peak of the force carried across the crack's line: the platen's own peak overshoots once the crack \
         runs, until the unloading wave reaches it. The platen moves at {} m/s, and local damping measures each \
         node's motion against its own mean over {} s.</p>",
        num(json.get("g_i").and_then(Value::as_f64).unwrap_or(f64::NAN), 3),
        num(json.get("characteristic_length").and_then(Value::as_f64).unwrap_or(f64::NAN), 3),
        num(json.get("speed").and_then(Value::as_f64).unwrap_or(f64::NAN), 3),
        num(json.get("mean_window").and_then(Value::as_f64).unwrap_or(f64::NAN), 4)
    );
    *s += &rows_table(
        Some(&file),
        json,
        "/references",
        &[
            Col("a, m", "a", Fmt::Num(3)),
            Col("critical load P_c, N", "critical_load", Fmt::Num(4)),
            Col("cohesive crack's load P_coh, N", "cohesive_load", Fmt::Num(4)),
            Col("Griffith stress, Pa", "griffith_stress", Fmt::Num(4)),
            Col("width factor F", "width_factor", Fmt::Num(4)),
            Col("ligament area, m^2", "ligament_area", Fmt::Num(3)),
        ],
    );
    *s += &rows_table(
        Some(&file),
        json,
        "/runs",
        &[
            Col("a, m", "a", Fmt::Num(3)),
            Col("law", "law_name", Fmt::Text),
            Col("h, m", "h", Fmt::Num(2)),
            Col("elements", "elements", Fmt::Int),
            Col("steps", "steps", Fmt::Int),
            Col("peak across the line, N", "section_peak", Fmt::Num(4)),
            Col("its error against P_c", "error", Fmt::Num(2)),
            Col("its error against P_coh", "cohesive_error", Fmt::Num(2)),
            Col("platen peak, N", "peak_load", Fmt::Num(4)),
            Col("its error", "platen_error", Fmt::Num(2)),
            Col("crack area, m^2", "crack_area", Fmt::Num(4)),
            Col("fracture energy / (G_I area)", "energy_ratio", Fmt::Num(4)),
            Col("energy balance residual", "balance_residual", Fmt::Num(2)),
            Col("wall time, s", "wall_seconds", Fmt::Num(3)),
        ],
    );
    *s += "<p>The trend of each crack length and law over the levels, from the peak force across the crack's \
          line: the change at each refinement and whether the changes shrink; for the softening law, where they \
          shrink in one direction, the observed order of convergence from the three finest levels, the limit it \
          extrapolates to and that limit's error; the exponent m of a fitted P = c h^m (a strength at a singular \
          tip gives 1/2, a converged load 0); and whether |error|, against P_c and against P_coh, falls at every \
          refinement.</p>\n";
    *s += &rows_table(
        Some(&file),
        json,
        "/trends",
        &[
            Col("a, m", "a", Fmt::Num(3)),
            Col("law", "law", Fmt::Text),
            Col("changes at each refinement, N", "changes", Fmt::List(3)),
            Col("changes shrink", "changes_shrink", Fmt::Text),
            Col("observed order", "order", Fmt::Num(3)),
            Col("extrapolated peak, N", "extrapolated", Fmt::Num(4)),
            Col("its error against P_c", "extrapolated_error", Fmt::Num(2)),
            Col("exponent m of P = c h^m", "load_exponent", Fmt::Num(2)),
            Col("|error| falls at every refinement", "error_falls", Fmt::Text),
            Col("|error against P_coh| falls", "cohesive_error_falls", Fmt::Text),
        ],
    );
}

fn beam(s: &mut String, st: &Study) {
    let (file, json) = (st.known.json_path(), &st.json);
    let number = |key: &str| json.get(key).and_then(Value::as_f64).unwrap_or(f64::NAN);
    let published = |k: usize| json.pointer(&format!("/published_peak/{k}")).and_then(Value::as_f64);
    if st.figure {
        figure_at(
            s,
            &st.known.figure_path(),
            "peak load against element size, load against crack-mouth opening and against deflection",
            "Left: the peak load against the element edge on the ligament under each law, with the experiment's \
             range over its tests in grey. Middle: the load against the crack-mouth opening on every level (the \
             softening law in thick lines, the brittle law in thin ones) over the experiment's envelope. Right: \
             the load against the loading strip's deflection.",
        );
    }
    let _ = writeln!(
        s,
        "<p>The half-notched beam of depth 50 mm of Gr&eacute;goire, Rojas-Solano &amp; Pijaudier-Cabot (Int. J. \
         Numer. Anal. Meth. Geomech. 37, 2013, 1434): 175 x 50 mm, 50 mm thick, on a pin and a roller 125 mm \
         apart, with unbreakable zones about them and about the loading strip (for the bearing plates), a \
         central notch 25 mm deep, loaded at mid-span; plane stress, E = 37 GPa, tensile strength 3.9 MPa, G_I = \
         {} J/m^2, so that l_ch = E G_I / f_t^2 = {} m, seven times the depth. The ligament is meshed on, so the \
         crack runs straight up from the notch. The experiment's peak load lies between {} and {} N over its \
         tests; its load against crack-mouth opening is the envelope distributed with the pypd code. Each run \
         goes on until the load has fallen to half its peak, so the process zone still spans much of the \
         ligament: the energy dissipated then exceeds G_I times the area of the springs fully broken.</p>",
        num(number("g_i"), 4),
        num(number("characteristic_length"), 3),
        published(0).map_or("-".into(), |x| num(x, 4)),
        published(1).map_or("-".into(), |x| num(x, 4)),
    );
    *s += &rows_table(
        Some(&file),
        json,
        "/runs",
        &[
            Col("law", "law_name", Fmt::Text),
            Col("h, m", "h", Fmt::Num(2)),
            Col("elements", "elements", Fmt::Int),
            Col("steps", "steps", Fmt::Int),
            Col("peak load, N", "peak_load", Fmt::Num(4)),
            Col("against the experiment's mid-range", "error", Fmt::Num(2)),
            Col("deflection at peak, m", "peak_travel", Fmt::Num(3)),
            Col("CMOD at peak, m", "cmod_at_peak", Fmt::Num(3)),
            Col("broken area, m^2", "crack_area", Fmt::Num(3)),
            Col("of it on the ligament, m^2", "crack_area_on_line", Fmt::Num(3)),
            Col("fracture energy / (G_I area)", "energy_ratio", Fmt::Num(3)),
            Col("energy balance residual", "balance_residual", Fmt::Num(2)),
            Col("wall time, s", "wall_seconds", Fmt::Num(3)),
        ],
    );
    *s += "<p>The trend of each law over the levels: the peak's change at each refinement, whether the changes \
          shrink, the two finest levels' difference and the exponent m of a fitted P = c h^m.</p>\n";
    *s += &rows_table(
        Some(&file),
        json,
        "/trends",
        &[
            Col("law", "law", Fmt::Text),
            Col("changes at each refinement, N", "changes", Fmt::List(3)),
            Col("changes shrink", "changes_shrink", Fmt::Text),
            Col("two finest differ by", "finest_two", Fmt::Num(2)),
            Col("exponent m of P = c h^m", "load_exponent", Fmt::Num(2)),
        ],
    );
    let _ = writeln!(
        s,
        "<p>Local damping acts against each node's motion less its mean over {} us; a longer window carries \
         load like a viscosity as the process zone opens. The loading-rate series in \
         <code>fracture-beam-rate/</code> was made with the beam held over its 5 mm support edges and a 20 us \
         window (<code>docs/results.md</code>, the test \
         <code>the_peak_converges_at_a_quarter_of_the_strip_speed</code>).</p>",
        num(number("mean_window") * 1e6, 3),
    );
}

fn mesh(s: &mut String, st: &Study) {
    let (file, json) = (st.known.json_path(), &st.json);
    let reach = json.get("reach_m").and_then(Value::as_f64).unwrap_or(f64::NAN);
    if st.figure {
        figure_at(
            s,
            &st.known.figure_path(),
            &format!("{} crack patterns", st.known.name),
            &format!(
                "Each panel: the broken bulk interfaces (red in tension, blue in shear) about the flaw (grey) when \
                 both wings had reached {} m, the flaw's length (the grey circles about the tips), with each wing's \
                 spine, along which its angles were taken, in black; the caption gives the initiation angles and the \
                 end orientations, the lower tip's first. Axes in mm.",
                num(reach, 2)
            ),
        );
    }
    *s += "<p>Each run: until both wings have reached the flaw's length and the platen load has fallen to half \
          its peak. Steps at which the first tensile break at a tip (onset), the first at the other tip, the first \
          bulk shear break and the wings' reach happened; \"order as expected\" is onset, then the other tip, then \
          the reach, with any bulk shear break after onset.</p>\n";
    *s += &rows_table(
        Some(&file),
        json,
        "/cases",
        &[
            Col("nominal h, m", "nominal_size", Fmt::Num(3)),
            Col("h, m", "element_size", Fmt::Num(4)),
            Col("elements", "elements", Fmt::Int),
            Col("onset step", "onset_step", Fmt::Int),
            Col("onset load, N", "onset_load", Fmt::Num(4)),
            Col("other tip, step", "second_tip_step", Fmt::Int),
            Col("first shear, step", "first_shear_step", Fmt::Int),
            Col("reach step", "reach_step", Fmt::Int),
            Col("initiation angles, deg", "wing_angles", Fmt::List(4)),
            Col("end orientations, deg", "end_orientations", Fmt::List(4)),
            Col("peak load, N", "peak_load", Fmt::Num(4)),
            Col("peak step", "peak_step", Fmt::Int),
            Col("half-peak step", "half_peak_step", Fmt::Int),
            Col("order as expected", "order_ok", Fmt::Text),
            Col("wall time, s", "wall_seconds", Fmt::Num(3)),
        ],
    );
    // The ranges per size, then over all runs; the sizes and the angle
    // counts from the runs, where the groups line up with the ranges.
    let groups = mesh_groups(json);
    let ranges = json.get("ranges").and_then(Value::as_array).map_or(&[][..], Vec::as_slice);
    let aligned = groups.len() + 1 == ranges.len();
    let count = |cases: &[&Value], key: &str| {
        cases
            .iter()
            .flat_map(|c| c.get(key).and_then(Value::as_array).into_iter().flatten())
            .filter(|a| !a.is_null())
            .count()
    };
    let all: Vec<&Value> = groups.iter().flat_map(|g| g.1.iter().copied()).collect();
    let _ = writeln!(
        s,
        "<p>Per element size and over all runs: ranges, means and standard deviations of the angles, and how many \
         lie within {} degrees of 70.5 (initiation) and 90 (end).</p>\n<table>",
        num(BAND, 2)
    );
    s.push_str(&head([
        "nominal h, m",
        "onset load range, N",
        "initiation angle range",
        "initiation mean",
        "sd",
        "end orientation range",
        "end mean",
        "sd",
        "initiation within band",
        "of",
        "end within band",
        "of",
        "peak load range, N",
    ]));
    for (i, r) in ranges.iter().enumerate() {
        let cases: &[&Value] = if !aligned {
            &[]
        } else if i < groups.len() {
            &groups[i].1
        } else {
            &all
        };
        let of = |key: &str| if aligned { int(count(cases, key) as i64) } else { MISSING.into() };
        s.push_str(&tr(Some(&file), &format!("/ranges/{i}")));
        // The study's own label (the size in mm) where the runs do not
        // line up with its ranges.
        match (aligned, groups.get(i)) {
            (true, Some(g)) => {
                let _ = write!(s, "<td>{}</td>", num(g.0, 3));
            }
            (true, None) => s.push_str("<td>all</td>"),
            _ => s.push_str(&td(r, "size_mm", Fmt::Text)),
        }
        for (key, fmt) in [
            ("onset_load", Fmt::Range(3)),
            ("initiation_angle", Fmt::Range(4)),
            ("mean_initiation_angle", Fmt::Num(3)),
            ("sd_initiation_angle", Fmt::Num(2)),
            ("end_orientation", Fmt::Range(4)),
            ("mean_end_orientation", Fmt::Num(3)),
            ("sd_end_orientation", Fmt::Num(2)),
            ("initiation_within_band", Fmt::Int),
        ] {
            s.push_str(&td(r, key, fmt));
        }
        let _ = write!(s, "<td>{}</td>", of("wing_angles"));
        s.push_str(&td(r, "ends_within_band", Fmt::Int));
        let _ = write!(s, "<td>{}</td>", of("end_orientations"));
        s.push_str(&td(r, "peak_load", Fmt::Range(3)));
        s.push_str("</tr>\n");
    }
    s.push_str("</table>\n");
    *s += "<p>Were each wing's angles independent normal draws with the means and standard deviations over all \
          runs:</p>\n<table>\n";
    for (title, key, fmt) in [
        ("chance a wing starts within the band of 70.5", "normal_model/p_initiation_in_band", Fmt::Num(3)),
        ("chance a wing ends within the band of 90", "normal_model/p_end_in_band", Fmt::Num(3)),
        ("chance every angle of a study this size lies in its band", "normal_model/p_all_in_band", Fmt::Num(3)),
        ("order of events the same in every run", "order_same_everywhere", Fmt::Text),
    ] {
        let _ = writeln!(s, "{}<th>{}</th>{}</tr>", tr(Some(&file), ""), escape(title), td(json, key, fmt));
    }
    s.push_str("</table>\n");
}

fn rate(s: &mut String, st: &Study) {
    let (file, json) = (st.known.json_path(), &st.json);
    if st.figure {
        let every = json.get("load_every_steps").and_then(Value::as_f64).unwrap_or(f64::NAN);
        figure_at(
            s,
            &st.known.figure_path(),
            "platen load against travel at each platen speed",
            &format!(
                "Each line: the platen load against its travel at one speed, read every {} steps; the dot marks \
                 its peak.",
                num(every, 3)
            ),
        );
    }
    let nodal = json.get("nodal_masses").and_then(Value::as_bool) == Some(true);
    let _ = writeln!(
        s,
        "<p>The embedded single-flaw scene (its own 2.6 mm mesh) at {} the paper's platen speed (1e-5 m/s){}, each \
         run until its platen load has fallen to half its peak; the wings' angles as the crack analysis takes \
         them, the lower tip's first.</p>",
        if nodal { "multiples of" } else { "fractions of" },
        if nodal { ", with nodal masses (every node at the stability limit of the one time step)" } else { "" }
    );
    *s += &rows_table(
        Some(&file),
        json,
        "/speeds",
        &[
            Col("speed, x the paper's", "factor", Fmt::Num(4)),
            Col("steps", "steps", Fmt::Int),
            Col("wing-onset load, N", "onset_load", Fmt::Num(4)),
            Col("peak load, N", "peak_load", Fmt::Num(4)),
            Col("travel at the peak, m", "peak_travel", Fmt::Num(3)),
            Col("fell to half the peak", "half_peak", Fmt::Text),
            Col("initiation angles, deg", "wing_angles", Fmt::List(4)),
            Col("end orientations, deg", "end_orientations", Fmt::List(4)),
            Col("wall time, s", "wall_seconds", Fmt::Num(3)),
        ],
    );
}
