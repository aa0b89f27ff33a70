//! Generated TOML: config files, `--set` arguments and campaign files built
//! from the real keys of an experiment's default config with values of any
//! type, edits of real documents, and raw text.

use std::sync::Arc;

use proptest::prelude::*;
use proptest::sample::Index;

/// The keys of one experiment's default config, and the words its string
/// values use (variant names such as `bending`), from which inputs are made.
#[derive(Debug)]
pub struct Keys {
    /// The experiment's name, as a campaign file writes it.
    pub experiment: &'static str,
    /// Every leaf of the default document: dotted path and default value.
    leaves: Vec<(Vec<String>, toml::Value)>,
    /// Every string value of the default document.
    words: Vec<String>,
}

impl Keys {
    /// The keys of the default document `default_toml`.
    ///
    /// # Panics
    /// If the document is not TOML or has no key (a bug of the experiment).
    pub fn of(experiment: &'static str, default_toml: &str) -> Arc<Keys> {
        let table: toml::Table = default_toml.parse().expect("the default config is TOML");
        let mut keys = Keys {
            experiment,
            leaves: Vec::new(),
            words: Vec::new(),
        };
        keys.collect(&table, &mut Vec::new());
        assert!(!keys.leaves.is_empty(), "the default config has keys");
        keys.words.sort();
        keys.words.dedup();
        Arc::new(keys)
    }

    fn collect(&mut self, table: &toml::Table, path: &mut Vec<String>) {
        for (name, value) in table {
            path.push(name.clone());
            match value {
                toml::Value::Table(sub) => self.collect(sub, path),
                leaf => {
                    if let toml::Value::String(s) = leaf {
                        self.words.push(s.clone());
                    }
                    self.leaves.push((path.clone(), leaf.clone()));
                }
            }
            path.pop();
        }
    }

    fn leaf(&self, index: &Index) -> &(Vec<String>, toml::Value) {
        index.get(&self.leaves)
    }
}

/// A TOML basic string (also a valid quoted key): `"…"` with escapes.
pub fn basic_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// One part of a dotted key: bare where TOML allows it, else quoted.
fn key_part(part: &str) -> String {
    let bare = !part.is_empty()
        && part
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        part.to_string()
    } else {
        basic_string(part)
    }
}

/// A dotted key as TOML writes it: `sample.radius`, `"odd key".x`.
pub fn dotted_key(path: &[String]) -> String {
    path.iter()
        .map(|p| key_part(p))
        .collect::<Vec<_>>()
        .join(".")
}

/// A float as TOML writes it.
fn float_text(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        format!("{x:?}")
    }
}

/// Numbers and words at the edges of what the parsers and the checks take.
const EDGE_VALUES: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "0.0",
    "-0.0",
    "0.5",
    "nan",
    "+nan",
    "-nan",
    "inf",
    "+inf",
    "-inf",
    "1e400",
    "-1e400",
    "5e-324",
    "1e-320",
    "1.7976931348623157e308",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775808",
    "18446744073709551615",
    "99999999999999999999999999999999",
    "0x7fffffffffffffff",
    "0xffffffffffffffff",
    "0o777",
    "0b1",
    "1_000",
    "1__0",
    "01",
    ".5",
    "5.",
    "1e",
    "true",
    "false",
    "\"\"",
    "''",
    "[]",
    "{}",
    "[[]]",
    "1979-05-27T07:32:00Z",
    "1979-05-27",
    "07:32:00",
    "\"\\u0000\"",
    "\"\\uD800\"",
    "\"💥\"",
];

/// How a generated value relates to the key it is given to.
#[derive(Clone, Debug)]
enum ValueForm {
    /// The key's default as the default document writes it.
    Default,
    /// The default (if a number) times 10^k.
    Scaled(i8),
    /// The default with its sign flipped.
    Negated,
    /// Any value, whatever the key's type.
    Any(String),
}

/// A scalar TOML value of any type, as text.
fn scalar() -> BoxedStrategy<String> {
    prop_oneof![
        3 => any::<i64>().prop_map(|i| i.to_string()),
        3 => any::<f64>().prop_map(float_text),
        3 => prop::sample::select(EDGE_VALUES).prop_map(str::to_string),
        1 => any::<bool>().prop_map(|b| b.to_string()),
        2 => "\\PC{0,12}".prop_map(|s| basic_string(&s)),
        1 => "[a-z_-]{0,12}".prop_map(|s| basic_string(&s)),
    ]
    .boxed()
}

/// A TOML value of any type as text: scalars, arrays, inline tables, and
/// text that is not a value at all.
fn any_value(words: &[String]) -> BoxedStrategy<String> {
    let words = words.to_vec();
    let word = prop::sample::select(words).prop_map(|w| basic_string(&w));
    prop_oneof![
        10 => scalar(),
        2 => word,
        2 => prop::collection::vec(scalar(), 0..4).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => prop::collection::vec(("[a-z_]{1,8}", scalar()), 0..3).prop_map(|kv| {
            let inner: Vec<String> = kv.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            format!("{{ {} }}", inner.join(", "))
        }),
        1 => "\\PC{0,10}",
    ]
    .boxed()
}

fn value_form(words: &[String]) -> BoxedStrategy<ValueForm> {
    prop_oneof![
        3 => Just(ValueForm::Default),
        2 => (-40i8..40).prop_map(ValueForm::Scaled),
        1 => Just(ValueForm::Negated),
        6 => any_value(words).prop_map(ValueForm::Any),
    ]
    .boxed()
}

fn render_value(form: ValueForm, default: &toml::Value) -> String {
    let scaled = |f: &dyn Fn(f64) -> f64| match default {
        toml::Value::Float(x) => float_text(f(*x)),
        toml::Value::Integer(i) => {
            let y = f(*i as f64);
            if y.fract() == 0.0 && y.abs() < 9.0e18 {
                format!("{}", y as i64)
            } else {
                float_text(y)
            }
        }
        other => other.to_string(),
    };
    match form {
        ValueForm::Default => default.to_string(),
        ValueForm::Scaled(k) => scaled(&|x| x * 10f64.powi(k.into())),
        ValueForm::Negated => scaled(&|x| -x),
        ValueForm::Any(text) => text,
    }
}

/// How a generated key relates to the real keys.
#[derive(Clone, Debug)]
enum KeyForm {
    /// The key itself.
    Exact,
    /// The key with one character of its last part replaced (a typo).
    Typo(Index, char),
    /// A part below the key, as if the value were a table.
    Below(String),
    /// The table above the key, given a value.
    Above,
    /// The key's last part alone, as if it were in another table.
    LastPart,
    /// Any key.
    Any(Vec<String>),
}

fn key_form() -> BoxedStrategy<KeyForm> {
    prop_oneof![
        12 => Just(KeyForm::Exact),
        2 => (any::<Index>(), any::<char>()).prop_map(|(i, c)| KeyForm::Typo(i, c)),
        1 => "[a-z]{1,6}".prop_map(KeyForm::Below),
        1 => Just(KeyForm::Above),
        1 => Just(KeyForm::LastPart),
        2 => prop::collection::vec("\\PC{0,8}", 1..4).prop_map(KeyForm::Any),
    ]
    .boxed()
}

fn render_key(form: KeyForm, path: &[String]) -> Vec<String> {
    let mut path = path.to_vec();
    match form {
        KeyForm::Exact => {}
        KeyForm::Typo(at, c) => {
            let last = path.last_mut().expect("a key has a part");
            let mut chars: Vec<char> = last.chars().collect();
            if !chars.is_empty() {
                let k = at.index(chars.len());
                chars[k] = c;
            }
            *last = chars.into_iter().collect();
        }
        KeyForm::Below(part) => path.push(part),
        KeyForm::Above => {
            if path.len() > 1 {
                path.pop();
            }
        }
        KeyForm::LastPart => path = path.split_off(path.len() - 1),
        KeyForm::Any(parts) => path = parts,
    }
    path
}

/// A value the key's check likely accepts: the default, or the default
/// times 10^±1.
fn plausible_form() -> BoxedStrategy<ValueForm> {
    prop_oneof![
        4 => Just(ValueForm::Default),
        1 => prop_oneof![Just(ValueForm::Scaled(-1)), Just(ValueForm::Scaled(1))],
    ]
    .boxed()
}

/// One real key with a plausible value.
fn plausible_entry(keys: &Arc<Keys>) -> BoxedStrategy<(Vec<String>, String)> {
    let keys = Arc::clone(keys);
    (any::<Index>(), plausible_form())
        .prop_map(move |(leaf, value)| {
            let (path, default) = keys.leaf(&leaf);
            (path.clone(), render_value(value, default))
        })
        .boxed()
}

/// One real key with a list of distinct plausible values, as a `[grid]` axis.
fn plausible_axis(keys: &Arc<Keys>) -> BoxedStrategy<(Vec<String>, String)> {
    let keys = Arc::clone(keys);
    (
        any::<Index>(),
        prop::collection::vec(plausible_form(), 1..4),
    )
        .prop_map(move |(leaf, forms)| {
            let (path, default) = keys.leaf(&leaf);
            let mut values: Vec<String> = Vec::new();
            for form in forms {
                let v = render_value(form, default);
                if !values.contains(&v) {
                    values.push(v);
                }
            }
            (path.clone(), format!("[{}]", values.join(", ")))
        })
        .boxed()
}

/// One `key = value` of `keys`' experiment: a dotted path and the value's text.
pub fn entry(keys: &Arc<Keys>) -> BoxedStrategy<(Vec<String>, String)> {
    let keys = Arc::clone(keys);
    (any::<Index>(), key_form(), value_form(&keys.words))
        .prop_map(move |(leaf, key, value)| {
            let (path, default) = keys.leaf(&leaf);
            (render_key(key, path), render_value(value, default))
        })
        .boxed()
}

/// A TOML document of `entries`: all as dotted keys at the top, or grouped
/// under a `[table]` header per first part.
fn render_document(entries: &[(Vec<String>, String)], tables: bool) -> String {
    let mut out = String::new();
    if !tables {
        for (path, value) in entries {
            out.push_str(&format!("{} = {value}\n", dotted_key(path)));
        }
        return out;
    }
    // The first part of the keys of each table (none: top level), and the
    // rest of each key with its value.
    type Group<'e> = (Option<&'e String>, Vec<(&'e [String], &'e String)>);
    let mut groups: Vec<Group> = Vec::new();
    for (path, value) in entries {
        let (head, rest) = match path.split_first() {
            Some((head, rest)) if !rest.is_empty() => (Some(head), rest),
            _ => (None, path.as_slice()),
        };
        match groups.iter_mut().find(|(h, _)| *h == head) {
            Some((_, members)) => members.push((rest, value)),
            None => groups.push((head, vec![(rest, value)])),
        }
    }
    // Keys outside any table come first, as TOML needs.
    groups.sort_by_key(|(head, _)| head.is_some());
    for (head, members) in groups {
        if let Some(head) = head {
            out.push_str(&format!("\n[{}]\n", key_part(head)));
        }
        for (rest, value) in members {
            out.push_str(&format!("{} = {value}\n", dotted_key(rest)));
        }
    }
    out
}

/// One edit of a text, at a character position.
#[derive(Clone, Debug)]
pub enum TextEdit {
    /// Removes up to n characters.
    Delete(Index, u8),
    /// Inserts text.
    Insert(Index, String),
    /// Repeats the line that holds the position.
    RepeatLine(Index),
    /// Cuts the text there.
    Truncate(Index),
}

fn text_edit() -> BoxedStrategy<TextEdit> {
    prop_oneof![
        3 => (any::<Index>(), 1u8..16).prop_map(|(i, n)| TextEdit::Delete(i, n)),
        3 => (any::<Index>(), prop_oneof!["\\PC{0,6}", "[\\[\\]{}=\",.#'\n ]{1,4}"])
            .prop_map(|(i, s)| TextEdit::Insert(i, s)),
        1 => any::<Index>().prop_map(TextEdit::RepeatLine),
        1 => any::<Index>().prop_map(TextEdit::Truncate),
    ]
    .boxed()
}

/// Up to four edits.
pub fn text_edits() -> BoxedStrategy<Vec<TextEdit>> {
    prop::collection::vec(text_edit(), 1..5).boxed()
}

/// `text` with `edits` applied in order.
pub fn apply_edits(text: &str, edits: &[TextEdit]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for edit in edits {
        let at = |i: &Index| i.index(chars.len() + 1);
        match edit {
            TextEdit::Delete(i, n) => {
                let start = at(i);
                let end = (start + usize::from(*n)).min(chars.len());
                chars.drain(start..end);
            }
            TextEdit::Insert(i, s) => {
                let k = at(i);
                chars.splice(k..k, s.chars());
            }
            TextEdit::RepeatLine(i) => {
                let k = at(i).min(chars.len());
                let start = chars[..k]
                    .iter()
                    .rposition(|&c| c == '\n')
                    .map_or(0, |p| p + 1);
                let end = chars[k..]
                    .iter()
                    .position(|&c| c == '\n')
                    .map_or(chars.len(), |p| k + p + 1);
                let line: Vec<char> = chars[start..end].to_vec();
                chars.splice(end..end, line);
            }
            TextEdit::Truncate(i) => {
                let k = at(i);
                chars.truncate(k);
            }
        }
    }
    chars.into_iter().collect()
}

/// A config file of `keys`' experiment: generated keys and values, the
/// default document with edits, or raw text.
pub fn config_file(keys: &Arc<Keys>, default_toml: &'static str) -> BoxedStrategy<String> {
    prop_oneof![
        4 => (prop::collection::vec(plausible_entry(keys), 0..6), any::<bool>())
            .prop_map(|(entries, tables)| render_document(&entries, tables)),
        6 => (prop::collection::vec(entry(keys), 0..8), any::<bool>())
            .prop_map(|(entries, tables)| render_document(&entries, tables)),
        2 => text_edits().prop_map(move |edits| apply_edits(default_toml, &edits)),
        1 => "\\PC{0,64}",
        1 => "[\\[\\]{}=\",.#'\na-z0-9 ]{0,48}",
    ]
    .boxed()
}

/// A `--set` argument: `key=value` from the real keys, malformed keys,
/// values with `=` inside, or anything.
pub fn set_arg(keys: &Arc<Keys>) -> BoxedStrategy<String> {
    let pairs = entry(keys).prop_map(|(path, value)| format!("{}={value}", path.join(".")));
    let spaced = entry(keys).prop_map(|(path, value)| format!(" {} = {value} ", path.join(".")));
    let unquoted = (entry(keys), "[a-zA-Z0-9_-]{0,12}")
        .prop_map(|((path, _), word)| format!("{}={word}", path.join(".")));
    let with_equals = (entry(keys), "\\PC{0,6}", "\\PC{0,6}")
        .prop_map(|((path, _), a, b)| format!("{}={a}={b}", path.join(".")));
    let huge = (entry(keys), 20usize..400)
        .prop_map(|((path, _), digits)| format!("{}=1{}", path.join("."), "0".repeat(digits)));
    prop_oneof![
        8 => pairs,
        1 => spaced,
        2 => unquoted,
        1 => with_equals,
        1 => huge,
        1 => prop::sample::select(&[
            "", "=", "==", "seed", "seed=", "=1", ".=1", "a..b=1", ".seed=1", "seed.=1",
            " . = ", "seed=1=2", "sample=1", "seed.x=1", "seed=-1", "seed=1.5",
        ][..])
        .prop_map(str::to_string),
        2 => "\\PC{0,24}",
    ]
    .boxed()
}

/// `--set` arguments of one run: mostly plausible ones, or any.
pub fn set_args(keys: &Arc<Keys>) -> BoxedStrategy<Vec<String>> {
    let plausible =
        plausible_entry(keys).prop_map(|(path, value)| format!("{}={value}", path.join(".")));
    prop_oneof![
        1 => prop::collection::vec(plausible, 1..4),
        2 => prop::collection::vec(set_arg(keys), 1..5),
    ]
    .boxed()
}

/// Seeds that a campaign accepts: distinct, few.
fn valid_seeds() -> BoxedStrategy<String> {
    prop_oneof![
        prop::collection::btree_set(0u64..50, 1..4).prop_map(|v| {
            let v: Vec<u64> = v.into_iter().collect();
            format!("seeds = [{}]", join(&v))
        }),
        (0u64..100, 1u64..4)
            .prop_map(|(first, count)| format!("seeds = {{ first = {first}, count = {count} }}")),
    ]
    .boxed()
}

/// The seeds of a campaign file, valid and not.
fn campaign_seeds() -> BoxedStrategy<String> {
    prop_oneof![
        4 => prop::collection::vec(0u64..20, 0..5)
            .prop_map(|v| format!("seeds = [{}]", join(&v))),
        4 => (0u64..100, 0u64..8).prop_map(|(first, count)| {
            format!("seeds = {{ first = {first}, count = {count} }}")
        }),
        1 => (any::<i64>(), any::<i64>()).prop_map(|(first, count)| {
            format!("seeds = {{ first = {first}, count = {count} }}")
        }),
        1 => Just(format!("seeds = {{ first = {}, count = 3 }}", i64::MAX - 1)),
        1 => prop::collection::vec(scalar(), 0..4)
            .prop_map(|v| format!("seeds = [{}]", v.join(", "))),
        1 => scalar().prop_map(|v| format!("seeds = {v}")),
        1 => Just(String::new()),
    ]
    .boxed()
}

fn join(values: &[u64]) -> String {
    values
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The first lines of a campaign file: experiment, name and base.
fn campaign_head(experiment: &'static str) -> BoxedStrategy<String> {
    let experiment_line = prop_oneof![
        8 => Just(format!("experiment = \"{experiment}\"")),
        1 => Just("experiment = \"fbm\"".to_string()),
        1 => scalar().prop_map(|v| format!("experiment = {v}")),
        1 => Just(String::new()),
    ];
    let name_line = prop_oneof![
        4 => Just(String::new()),
        2 => "[a-z][a-z0-9_-]{0,12}".prop_map(|n| format!("name = \"{n}\"")),
        1 => "\\PC{0,10}".prop_map(|n| format!("name = {}", basic_string(&n))),
        1 => prop::sample::select(&["\"\"", "\"..\"", "\"a/b\"", "\".hidden\"", "1", "[]"][..])
            .prop_map(|n| format!("name = {n}")),
    ];
    let base_line = prop_oneof![
        6 => Just(String::new()),
        3 => Just(format!("base = \"{BASE_FILE}\"")),
        1 => Just("base = \"no-such-base.toml\"".to_string()),
        1 => scalar().prop_map(|v| format!("base = {v}")),
    ];
    (experiment_line, name_line, base_line)
        .prop_map(|(e, n, b)| format!("{e}\n{n}\n{b}\n"))
        .boxed()
}

/// The file name of a campaign's base config, next to the campaign file.
pub const BASE_FILE: &str = "base.toml";

/// A campaign file of `keys`' experiment that is mostly right: the
/// experiment, valid seeds, real keys with plausible values.
fn plausible_campaign(keys: &Arc<Keys>) -> BoxedStrategy<String> {
    let head = format!("experiment = \"{}\"\n", keys.experiment);
    let set = prop::collection::vec((plausible_entry(keys), any::<bool>()), 0..3);
    let grid = prop::collection::vec((plausible_axis(keys), any::<bool>()), 0..3);
    (valid_seeds(), set, grid)
        .prop_map(move |(seeds, set, grid)| {
            render_campaign(format!("{head}{seeds}\n"), &set, &grid)
        })
        .boxed()
}

/// The text of a campaign file: the head, then `[set]` and `[grid]` with
/// each key quoted whole (`"a.b" = …`) or as sub-tables (`a.b = …`).
fn render_campaign(
    head: String,
    set: &[((Vec<String>, String), bool)],
    grid: &[((Vec<String>, String), bool)],
) -> String {
    let mut out = head;
    for (header, entries) in [("[set]", set), ("[grid]", grid)] {
        if entries.is_empty() {
            continue;
        }
        out.push_str(&format!("\n{header}\n"));
        for ((path, value), quoted) in entries {
            let key = if *quoted {
                basic_string(&path.join("."))
            } else {
                dotted_key(path)
            };
            out.push_str(&format!("{key} = {value}\n"));
        }
    }
    out
}

/// A campaign file of `keys`' experiment, as generated keys and values.
fn generated_campaign(keys: &Arc<Keys>) -> BoxedStrategy<String> {
    let set = prop::collection::vec((entry(keys), any::<bool>()), 0..4);
    let grid_axis = (
        entry(keys),
        prop::collection::vec(any_value(&keys.words), 0..4),
        any::<u8>(),
    )
        .prop_map(|((path, first), rest, form)| {
            let mut values = vec![first];
            values.extend(rest);
            // Mostly a list; sometimes a single value, an empty list or a repeat.
            let list = match form % 8 {
                0 => values[0].clone(),
                1 => "[]".to_string(),
                2 => format!("[{0}, {0}]", values[0]),
                _ => format!("[{}]", values.join(", ")),
            };
            (path, list)
        });
    let grid = prop::collection::vec((grid_axis, any::<bool>()), 0..3);
    let stray = prop_oneof![
        6 => Just(String::new()),
        1 => "[a-z]{1,8}".prop_map(|k| format!("{k} = 1\n")),
        1 => Just("[set]\n".to_string()),
        1 => Just("[grid]\n".to_string()),
        1 => Just("[[grid]]\n".to_string()),
    ];
    (
        campaign_head(keys.experiment),
        campaign_seeds(),
        set,
        grid,
        stray,
    )
        .prop_map(|(head, seeds, set, grid, stray)| {
            render_campaign(format!("{head}{seeds}\n{stray}"), &set, &grid)
        })
        .boxed()
}

/// A campaign file of `keys`' experiment: generated, generated and edited,
/// one of `examples` (real campaign files) edited, or raw text.
pub fn campaign_file(keys: &Arc<Keys>, examples: &Arc<Vec<String>>) -> BoxedStrategy<String> {
    let examples = Arc::clone(examples);
    prop_oneof![
        4 => plausible_campaign(keys),
        5 => generated_campaign(keys),
        2 => (generated_campaign(keys), text_edits())
            .prop_map(|(text, edits)| apply_edits(&text, &edits)),
        2 => (any::<Index>(), text_edits())
            .prop_map(move |(which, edits)| apply_edits(which.get::<String>(&examples), &edits)),
        1 => "\\PC{0,64}",
    ]
    .boxed()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::strategy::ValueTree;

    #[test]
    fn keys_are_quoted_where_toml_needs_it() {
        let path = vec![
            "sample".to_string(),
            "odd key".to_string(),
            "\"".to_string(),
        ];
        assert_eq!(dotted_key(&path), r#"sample."odd key"."\"""#);
        let doc = format!("{} = 1", dotted_key(&path));
        assert!(doc.parse::<toml::Table>().is_ok(), "{doc}");
        assert_eq!(basic_string("a\u{1}"), "\"a\\u0001\"");
    }

    #[test]
    fn edits_stay_on_character_boundaries() {
        let mut runner = proptest::test_runner::TestRunner::deterministic();
        runner
            .run(&("\\PC{0,12}", text_edits()), |(text, edits)| {
                // Positions count characters, so no edit splits one (a panic).
                apply_edits(&text, &edits);
                prop_assert_eq!(apply_edits(&text, &[]), text);
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn plausible_documents_load() {
        let keys = Keys::of("impact", shatter_3d::config::DEFAULT_TOML);
        let mut runner = proptest::test_runner::TestRunner::deterministic();
        let strategy = prop::collection::vec(plausible_entry(&keys), 0..3);
        let mut loaded = 0;
        for _ in 0..50 {
            let entries = strategy.new_tree(&mut runner).unwrap().current();
            let text = render_document(&entries, true);
            assert!(text.parse::<toml::Table>().is_ok(), "{text}");
            let sets: Vec<String> = entries
                .iter()
                .map(|(path, value)| format!("{}={value}", path.join(".")))
                .collect();
            let source = shatter::impact_run::SOURCE;
            loaded += usize::from(
                shatter_io::config::load::<shatter_3d::config::ImpactConfig>(
                    &source, None, &sets, None,
                )
                .is_ok(),
            );
        }
        assert!(loaded >= 10, "only {loaded} of 50 plausible configs load");
    }
}
