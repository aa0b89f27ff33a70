//! Generated run-directory files: `summary.json` from a real summary with
//! keys removed, retyped or added, and CSV tables with the headers of the
//! schema's rows and cells of every kind.

use proptest::prelude::*;
use proptest::sample::Index;
use shatter_io::schema::{
    BendBreakRow, BendTimeseriesRow, BreakRow, FragmentHistoryRow, FragmentRow, HalfHeightRow,
    HealRow, ImpactTimeseriesRow, InterfaceRow, ParticleRow, Row, StressMapRow,
};

use crate::toml_text::{apply_edits, text_edits};

/// A real `summary.json` of `shatter impact` (docs/results/data/c4).
pub const IMPACT_SUMMARY: &str = include_str!("../seeds/impact_summary.json");
/// A real `summary.json` of `shatter bend` (docs/results/data/bend-page).
pub const BEND_SUMMARY: &str = include_str!("../seeds/bend_summary.json");

/// The file name and header of one table of the run directory.
#[derive(Clone, Copy, Debug)]
pub struct Table {
    /// File name in the run directory.
    pub file: &'static str,
    /// Column names.
    pub header: &'static [&'static str],
}

const fn table<R: Row>() -> Table {
    Table {
        file: R::FILE,
        header: R::HEADER,
    }
}

/// Every table of the schema, and the collected table of a campaign
/// (`shatter collect`, the columns that `shatter analyze` reads).
pub const TABLES: &[Table] = &[
    Table {
        file: "collected.csv",
        header: &[
            "point",
            "seed",
            "radius",
            "velocity",
            "sample.radius",
            "impact.velocity",
            "total_mass",
            "m_max_over_m_tot",
            "m_second_over_m_tot",
            "damage",
            "broken_beams",
            "particles",
            "max_compression",
            "last_contact_time",
            "mean_mass",
            "shatter_commit",
        ],
    },
    table::<BreakRow>(),
    table::<BendBreakRow>(),
    table::<ImpactTimeseriesRow>(),
    table::<BendTimeseriesRow>(),
    table::<FragmentRow>(),
    table::<ParticleRow>(),
    table::<HealRow>(),
    table::<FragmentHistoryRow>(),
    table::<InterfaceRow>(),
    table::<HalfHeightRow>(),
    table::<StressMapRow>(),
];

/// A JSON value of any type, as text; some of them no JSON number type holds.
fn json_value() -> BoxedStrategy<String> {
    let scalar = prop_oneof![
        1 => Just("null".to_string()),
        1 => any::<bool>().prop_map(|b| b.to_string()),
        3 => any::<i64>().prop_map(|i| i.to_string()),
        2 => any::<u64>().prop_map(|u| u.to_string()),
        3 => any::<f64>()
            .prop_filter("finite", |x| x.is_finite())
            .prop_map(|x| format!("{x:?}")),
        2 => prop::sample::select(
            &[
                "0", "-0", "1e400", "-1e400", "1e-400", "18446744073709551616", "4294967296",
                "-1", "1.5", "1E5", "NaN", "Infinity", "01", "1.", ".5", "\"\"", "\"1\"",
                "\"impact\"", "\"bend\"", "[]", "{}", "[null]",
            ][..]
        )
        .prop_map(str::to_string),
        2 => "\\PC{0,10}".prop_map(|s| serde_json::Value::String(s).to_string()),
    ];
    prop_oneof![
        6 => scalar.clone(),
        1 => prop::collection::vec(scalar.clone(), 0..4).prop_map(|v| format!("[{}]", v.join(","))),
        1 => prop::collection::vec(("[a-z_]{1,8}", scalar), 0..3).prop_map(|kv| {
            let inner: Vec<String> = kv
                .iter()
                .map(|(k, v)| format!("{}:{v}", serde_json::Value::String(k.clone())))
                .collect();
            format!("{{{}}}", inner.join(","))
        }),
    ]
    .boxed()
}

/// One change of a summary.
#[derive(Clone, Debug)]
enum SummaryEdit {
    /// Removes a key.
    Remove(Index),
    /// Gives a key another value.
    Retype(Index, String),
    /// Adds a key (a duplicate when it exists).
    Add(String, String),
}

fn summary_edit() -> BoxedStrategy<SummaryEdit> {
    prop_oneof![
        3 => any::<Index>().prop_map(SummaryEdit::Remove),
        4 => (any::<Index>(), json_value()).prop_map(|(k, v)| SummaryEdit::Retype(k, v)),
        1 => (
            prop_oneof![
                "[a-z_]{1,12}",
                Just("schema_version".to_string()),
                Just("experiment".to_string())
            ],
            json_value()
        )
            .prop_map(|(k, v)| SummaryEdit::Add(k, v)),
    ]
    .boxed()
}

/// `template` (a JSON object) with `edits`, written as JSON text.
fn edit_summary(template: &str, edits: &[SummaryEdit]) -> String {
    let map: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(template).expect("the summary seed is a JSON object");
    let mut entries: Vec<(String, String)> = map
        .into_iter()
        .map(|(k, v)| (serde_json::Value::String(k).to_string(), v.to_string()))
        .collect();
    for edit in edits {
        match edit {
            SummaryEdit::Remove(k) if !entries.is_empty() => {
                entries.remove(k.index(entries.len()));
            }
            SummaryEdit::Retype(k, v) if !entries.is_empty() => {
                let n = entries.len();
                entries[k.index(n)].1 = v.clone();
            }
            SummaryEdit::Add(k, v) => {
                entries.push((serde_json::Value::String(k.clone()).to_string(), v.clone()))
            }
            _ => {}
        }
    }
    let body: Vec<String> = entries.iter().map(|(k, v)| format!("{k}:{v}")).collect();
    format!("{{{}}}", body.join(","))
}

/// A `summary.json`: one of the real summaries edited, as JSON or also as
/// text, deep nesting, or raw text.
pub fn summary() -> BoxedStrategy<String> {
    let template = prop_oneof![Just(IMPACT_SUMMARY), Just(BEND_SUMMARY)];
    let edited = (template, prop::collection::vec(summary_edit(), 0..5))
        .prop_map(|(t, edits)| edit_summary(t, &edits));
    prop_oneof![
        8 => edited.clone(),
        2 => (edited, text_edits()).prop_map(|(text, edits)| apply_edits(&text, &edits)),
        1 => (1usize..400, prop::sample::select(&["[", "{\"a\":", "[{\"x\":"][..]))
            .prop_map(|(depth, open)| open.repeat(depth)),
        1 => "\\PC{0,64}",
    ]
    .boxed()
}

/// The kind of value a column holds, from its name.
fn column_kind(name: &str) -> u8 {
    const INTEGERS: &[&str] = &[
        "step",
        "beam",
        "i",
        "j",
        "fragment",
        "particles",
        "particle",
        "broken_beams",
        "beams",
        "healed_beams",
        "fragments",
        "single_particle_fragments",
        "point",
        "seed",
    ];
    match name {
        "mode" => 1,
        "intact" => 2,
        n if INTEGERS.contains(&n) => 3,
        _ => 0,
    }
}

/// One cell of a generated table.
#[derive(Clone, Debug)]
enum CellForm {
    /// A value of the column's kind, drawn from these bits.
    Fit(u64),
    /// Anything at all.
    Any(String),
}

fn cell() -> BoxedStrategy<CellForm> {
    prop_oneof![
        12 => any::<u64>().prop_map(CellForm::Fit),
        1 => prop::sample::select(
            &[
                "", "NaN", "nan", "inf", "-inf", "1e400", "-1", "-0", "18446744073709551616",
                "4294967296", "0x10", " 1", "1 ", "\"1\"", "true", "TRUE", "stretch", "Bend",
                "💥", "\"a,b\"", "\"\"\"\"", "\"\n\"",
            ][..]
        )
        .prop_map(|s| CellForm::Any(s.to_string())),
        1 => "\\PC{0,8}".prop_map(CellForm::Any),
    ]
    .boxed()
}

fn render_cell(form: &CellForm, column: Option<&str>) -> String {
    match form {
        CellForm::Any(s) => s.clone(),
        CellForm::Fit(bits) => match column.map_or(0, column_kind) {
            1 => ["stretch", "bend"][(bits & 1) as usize].to_string(),
            2 => ["true", "false"][(bits & 1) as usize].to_string(),
            3 => (bits % 100_000).to_string(),
            _ if bits % 64 == 0 => "NaN".to_string(),
            _ => format!("{:?}", (bits % 2_000_000) as f64 * 1e-6 - 1.0),
        },
    }
}

/// How a generated header relates to the table's.
#[derive(Clone, Debug)]
enum HeaderForm {
    Exact,
    Drop(Index),
    Repeat(Index),
    Rename(Index, String),
    Reversed,
    Empty,
}

fn header_form() -> BoxedStrategy<HeaderForm> {
    prop_oneof![
        10 => Just(HeaderForm::Exact),
        1 => any::<Index>().prop_map(HeaderForm::Drop),
        1 => any::<Index>().prop_map(HeaderForm::Repeat),
        1 => (any::<Index>(), "\\PC{0,6}").prop_map(|(i, s)| HeaderForm::Rename(i, s)),
        1 => Just(HeaderForm::Reversed),
        1 => Just(HeaderForm::Empty),
    ]
    .boxed()
}

fn render_header(form: &HeaderForm, header: &[&str]) -> Vec<String> {
    let mut names: Vec<String> = header.iter().map(|s| s.to_string()).collect();
    let n = names.len();
    match form {
        HeaderForm::Exact => {}
        HeaderForm::Drop(i) => {
            names.remove(i.index(n));
        }
        HeaderForm::Repeat(i) => {
            let name = names[i.index(n)].clone();
            names.push(name);
        }
        HeaderForm::Rename(i, s) => names[i.index(n)] = s.clone(),
        HeaderForm::Reversed => names.reverse(),
        HeaderForm::Empty => names.clear(),
    }
    names
}

/// A CSV table of one of [`TABLES`]: its index there and the file's bytes
/// (a header like the table's, rows of cells of the columns' kinds or not,
/// some rows short or long; sometimes edited as text or not UTF-8).
pub fn csv_table() -> BoxedStrategy<(usize, Vec<u8>)> {
    let row = (prop::collection::vec(cell(), 0..20), -1i8..=1);
    let generated = (
        any::<Index>(),
        header_form(),
        prop::collection::vec(row, 0..6),
        any::<bool>(),
    )
        .prop_map(|(which, header, rows, crlf)| {
            let k = which.index(TABLES.len());
            let names = render_header(&header, TABLES[k].header);
            let end = if crlf { "\r\n" } else { "\n" };
            let mut text = names.join(",") + end;
            for (cells, extra) in rows {
                let len = (names.len() as isize + isize::from(extra)).max(0) as usize;
                let line: Vec<String> = (0..len)
                    .map(|c| {
                        let form = cells.get(c).cloned().unwrap_or(CellForm::Fit(c as u64));
                        render_cell(&form, names.get(c).map(String::as_str))
                    })
                    .collect();
                text.push_str(&line.join(","));
                text.push_str(end);
            }
            (k, text)
        })
        .boxed();
    prop_oneof![
        8 => generated.clone().prop_map(|(k, text)| (k, text.into_bytes())),
        2 => (generated.clone(), text_edits())
            .prop_map(|((k, text), edits)| (k, apply_edits(&text, &edits).into_bytes())),
        1 => (generated, any::<Index>(), prop::collection::vec(128u8.., 1..3)).prop_map(
            |((k, text), at, bad)| {
                let mut bytes = text.into_bytes();
                let i = at.index(bytes.len() + 1);
                bytes.splice(i..i, bad);
                (k, bytes)
            }
        ),
        1 => (any::<Index>(), "\\PC{0,64}")
            .prop_map(|(which, text)| (which.index(TABLES.len()), text.into_bytes())),
    ]
    .boxed()
}

#[cfg(test)]
mod tests {
    use super::*;
    use shatter_io::schema::{BendSummary, ImpactSummary, parse_summary};
    use std::path::Path;

    #[test]
    fn the_summary_seeds_read_as_their_schema() {
        let path = Path::new("summary.json");
        parse_summary::<ImpactSummary>(IMPACT_SUMMARY, path).expect("impact seed");
        parse_summary::<BendSummary>(BEND_SUMMARY, path).expect("bend seed");
        // Unedited, the template is written back as the same JSON.
        let back: serde_json::Value =
            serde_json::from_str(&edit_summary(IMPACT_SUMMARY, &[])).unwrap();
        assert_eq!(
            back,
            serde_json::from_str::<serde_json::Value>(IMPACT_SUMMARY).unwrap()
        );
    }
}
