//! The performance section of the page: the latest criterion results,
//! with the machine, the thread count and the version they belong to.

use std::fmt::Write as _;

use serde_json::Value;

use super::table::{Col, Fmt, escape, figure, kv_table, str_at, table};
use crate::report::bench::SKIPPED_SHARE;
use crate::report::format::num;

pub fn section(s: &mut String, v: &Value) {
    *s += "<h2 id=\"performance\">Performance</h2>\n";
    let Some(p) = v.get("performance").filter(|p| !p.is_null()) else {
        *s += "<p class=\"note\">No benchmark results were found (criterion writes them under \
              <code>target/criterion/</code> when <code>cargo bench -p fdem-benches</code> runs), so this \
              section is left out.</p>\n";
        return;
    };
    let _ = writeln!(
        s,
        "<p>The latest criterion results found, in <code>{}</code> (median time per iteration; \
         element-steps per second = elements / median). These are timings of whatever machine ran them: the \
         machine and the thread count below are those of the process that read them, and the benchmarks run on \
         the same default thread pool unless <code>RAYON_NUM_THREADS</code> was set when they ran.</p>",
        escape(str_at(p, "/source").unwrap_or("?"))
    );
    let carried = str_at(p, "/carried_from");
    if let Some(version) = carried {
        let _ = writeln!(
            s,
            "<p class=\"note\">No criterion results were found when this report was made: these are the \
             previous report's, measured with fdem {}, carried over.</p>",
            escape(version)
        );
    }
    *s += &kv_table(
        v,
        "",
        &[
            Col("machine", "performance/machine", Fmt::Text),
            Col("threads", "performance/threads", Fmt::Int),
            Col("fdem version", if carried.is_some() { "performance/carried_from" } else { "fdem_version" }, Fmt::Text),
        ],
    );
    let _ = writeln!(
        s,
        "<p>A stage's share of its step is its median over that of the whole step of the same model; a stage \
         under {}% of its step did not run in the timed steps (the broad phase is rebuilt only when a face \
         has moved far enough): it is marked skipped and left out of the figure.</p>",
        num(SKIPPED_SHARE * 100.0, 2)
    );
    *s += &table(
        v,
        "/performance/rows",
        &[
            Col("benchmark", "id", Fmt::Text),
            Col("elements", "elements", Fmt::Int),
            Col("median, s", "median_seconds", Fmt::Num(4)),
            Col("element-steps per second", "element_steps_per_second", Fmt::Num(4)),
            Col("share of its step", "share_of_step", Fmt::Num(3)),
            Col("skipped", "skipped", Fmt::Text),
        ],
    );
    let threads = p.get("threads").and_then(Value::as_u64).unwrap_or(0);
    figure(
        s,
        str_at(p, "/figure"),
        "benchmark throughput",
        &format!(
            "Element-steps per second by benchmark, on a log axis (skipped stages left out): {}, {threads} \
             thread{}, fdem {}.",
            escape(str_at(p, "/machine").unwrap_or("?")),
            if threads == 1 { "" } else { "s" },
            escape(carried.or(str_at(v, "/fdem_version")).unwrap_or("?"))
        ),
    );
}
