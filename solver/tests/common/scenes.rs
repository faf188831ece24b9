//! Scene texts shared by test targets (included with `#[path]`; not a
//! target; plain text edits, so the library's own unit tests include it
//! too).

/// A single-flaw scene text (`text`, at any element size) made a static
/// relaxation: no flaw, a dead load of 0.1 MPa on the top instead of the
/// platen, no initial motion and no stop past a peak, kinetic damping with
/// a search over three motions at its restarts instead of local damping,
/// and springs out of reach of breaking.
pub fn static_search_relaxation(text: &str) -> String {
    let start = text.find("[[geometry.flaw]]").expect("a flaw");
    let end = start + text[start..].find("[material]").expect("a [material] after the flaws");
    let mut text = format!("{}{}", &text[..start], &text[end..]);
    let platen = text.find("kind = \"velocity\"\nvy = ").expect("a velocity boundary");
    let vy = platen + text[platen..].find("vy = ").unwrap();
    let line_end = vy + text[vy..].find('\n').expect("a line after the speed");
    text.replace_range(platen..line_end, "kind = \"traction\"\nty = -1e5");
    [
        ("\nstop_below_peak = 0.5", "\n"),
        ("\ninitial_velocity = \"uniaxial\"", "\n"),
        ("alpha = 0.8\nmean_steps = 1000", "kind = \"kinetic\"\nsearch = 3"),
        ("tensile_strength = 20e3", "tensile_strength = 1e12"),
        ("cohesion = 100e3", "cohesion = 1e12"),
    ]
    .iter()
    .fold(text, |t, (a, b)| {
        assert!(t.contains(a), "the scene has no `{a}`");
        t.replacen(a, b, 1)
    })
}
