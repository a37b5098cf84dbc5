//! One table per node, the single source of truth for its parameters:
//! name, type and default, unit, description (with the equation it
//! tunes), range, whether it may change at run time, and where it lives in
//! the node's configuration. Declarations, type and range checks,
//! `describe_parameters`, `--help` and the parameter files in `msg_config/`
//! all come from it.

use std::fmt::Write as _;

use super::{ParamError, ParamValue};

/// The closed interval a numeric parameter must lie in, as
/// `rcl_interfaces/FloatingPointRange` and `IntegerRange` describe it
/// (bounds included, no step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Range {
    /// No range (strings, bools, arrays, or a number without bounds).
    #[default]
    None,
    /// `from <= value <= to`.
    Float {
        /// Lower bound.
        from: f64,
        /// Upper bound.
        to: f64,
    },
    /// `from <= value <= to`.
    Integer {
        /// Lower bound.
        from: i64,
        /// Upper bound.
        to: i64,
    },
}

impl Range {
    /// `[from, to]` for a double.
    pub const fn float(from: f64, to: f64) -> Range {
        Range::Float { from, to }
    }

    /// `[from, to]` for an integer.
    pub const fn integer(from: i64, to: i64) -> Range {
        Range::Integer { from, to }
    }

    /// Whether `value` lies in the range (a value of another type is left
    /// to the type check).
    pub fn contains(&self, value: &ParamValue) -> bool {
        match (self, value) {
            (Range::Float { from, to }, ParamValue::Double(v)) => (*from..=*to).contains(v),
            (Range::Float { from, to }, ParamValue::Integer(v)) => {
                (*from..=*to).contains(&(*v as f64))
            }
            (Range::Integer { from, to }, ParamValue::Integer(v)) => (*from..=*to).contains(v),
            _ => true,
        }
    }

    /// `[from, to]`, or empty without a range.
    pub fn text(&self) -> String {
        match self {
            Range::None => String::new(),
            Range::Float { from, to } => format!("[{}, {}]", short(*from), short(*to)),
            Range::Integer { from, to } => format!("[{from}, {to}]"),
        }
    }
}

/// A number as short as it reads exactly: `0.1`, `1e-6`, `100000000`.
fn short(v: f64) -> String {
    let plain = format!("{v}");
    let sci = format!("{v:e}");
    if sci.len() < plain.len() {
        sci
    } else {
        plain
    }
}

/// What a client learns of a parameter besides its value
/// (`rcl_interfaces/ParameterDescriptor` without name and type).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Descriptor {
    /// What it is, its unit, range and equation.
    pub description: String,
    /// Further rules in words (the choices of a string).
    pub constraints: String,
    /// Set only at start-up.
    pub read_only: bool,
    /// Bounds.
    pub range: Range,
}

/// Where a parameter lives in the configuration `C`, and its type.
pub enum Slot<C> {
    /// `PARAMETER_DOUBLE`.
    Double(fn(&mut C) -> &mut f64),
    /// `PARAMETER_INTEGER`.
    Integer(fn(&mut C) -> &mut i64),
    /// `PARAMETER_BOOL`.
    Bool(fn(&mut C) -> &mut bool),
    /// `PARAMETER_DOUBLE_ARRAY`.
    DoubleArray(fn(&mut C) -> &mut Vec<f64>),
    /// `PARAMETER_STRING`, one of `choices`.
    Choice {
        /// The allowed values.
        choices: &'static [&'static str],
        /// The value in force.
        get: fn(&C) -> String,
        /// Takes one of `choices` (already checked).
        set: fn(&mut C, &str) -> Result<(), ParamError>,
    },
    /// `PARAMETER_STRING`, any text (a file path, say); the table's
    /// `validate` says what text is acceptable.
    Text(fn(&mut C) -> &mut String),
}

/// One parameter of a node.
pub struct ParamSpec<C> {
    /// ROS name.
    pub name: &'static str,
    /// SI unit (`m`, `m/s`, `1/s`, `rad`, ...), empty when dimensionless.
    pub unit: &'static str,
    /// What it is and which equation it tunes, one line.
    pub description: &'static str,
    /// Bounds, checked on every set.
    pub range: Range,
    /// Set only at start-up (command line or parameter file); a set at run
    /// time is refused, because the node reads it once.
    pub read_only: bool,
    /// A comment line heading a group of parameters in the parameter file.
    pub section: Option<&'static str>,
    /// Where it lives.
    pub slot: Slot<C>,
}

impl<C> ParamSpec<C> {
    /// A double parameter, settable at run time.
    pub const fn double(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        range: Range,
        slot: fn(&mut C) -> &mut f64,
    ) -> Self {
        Self::new(name, unit, description, range, Slot::Double(slot))
    }

    /// An integer parameter (dimensionless), settable at run time.
    pub const fn integer(
        name: &'static str,
        description: &'static str,
        range: Range,
        slot: fn(&mut C) -> &mut i64,
    ) -> Self {
        Self::new(name, "", description, range, Slot::Integer(slot))
    }

    /// A parameter of any slot, settable at run time.
    pub const fn new(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        range: Range,
        slot: Slot<C>,
    ) -> Self {
        ParamSpec {
            name,
            unit,
            description,
            range,
            read_only: false,
            section: None,
            slot,
        }
    }

    /// The same, read at start-up only.
    pub const fn start_only(self) -> Self {
        ParamSpec {
            read_only: true,
            ..self
        }
    }

    /// The same, heading a group `title` of the parameter file.
    pub const fn first_of(self, title: &'static str) -> Self {
        ParamSpec {
            section: Some(title),
            ..self
        }
    }
}

impl<C: Clone> ParamSpec<C> {
    /// The value in `c`.
    pub fn get(&self, c: &C) -> ParamValue {
        let mut c = c.clone();
        match &self.slot {
            Slot::Double(f) => ParamValue::Double(*f(&mut c)),
            Slot::Integer(f) => ParamValue::Integer(*f(&mut c)),
            Slot::Bool(f) => ParamValue::Bool(*f(&mut c)),
            Slot::DoubleArray(f) => ParamValue::DoubleArray(f(&mut c).clone()),
            Slot::Choice { get, .. } => ParamValue::String(get(&c)),
            Slot::Text(f) => ParamValue::String(f(&mut c).clone()),
        }
    }

    /// Sets `value` in `c` after checking its type and range (integers are
    /// widened for a double, as `rcl` does for overrides).
    ///
    /// # Errors
    /// A wrong type, a value outside the range, or a choice not offered.
    pub fn set(&self, c: &mut C, value: &ParamValue) -> Result<(), ParamError> {
        let wrong = || {
            ParamError::wrong_type(
                self.name,
                format!("{}, got {}", self.type_text(), value.type_name()),
            )
        };
        if !self.range.contains(value) {
            return Err(ParamError::Invalid(format!(
                "{} = {value} must lie in {}{}",
                self.name,
                self.range.text(),
                unit_suffix(self.unit)
            )));
        }
        match &self.slot {
            Slot::Double(f) => *f(c) = value.as_f64().ok_or_else(wrong)?,
            Slot::Integer(f) => *f(c) = value.as_i64().ok_or_else(wrong)?,
            Slot::Bool(f) => *f(c) = value.as_bool().ok_or_else(wrong)?,
            Slot::DoubleArray(f) => *f(c) = value.as_f64_array().ok_or_else(wrong)?,
            Slot::Choice { choices, set, .. } => {
                let s = value.as_str().ok_or_else(wrong)?;
                if !choices.contains(&s) {
                    return Err(ParamError::Invalid(format!(
                        "{} `{s}` must be one of {}",
                        self.name,
                        choices.join(", ")
                    )));
                }
                set(c, s)?;
            }
            Slot::Text(f) => *f(c) = value.as_str().ok_or_else(wrong)?.to_string(),
        }
        Ok(())
    }

    /// `double`, `integer`, `bool`, `double array` or `string`.
    pub fn type_text(&self) -> &'static str {
        match self.slot {
            Slot::Double(_) => "a double",
            Slot::Integer(_) => "an integer",
            Slot::Bool(_) => "a bool",
            Slot::DoubleArray(_) => "a double array",
            Slot::Choice { .. } | Slot::Text(_) => "a string",
        }
    }

    /// What else the value must satisfy, in words (the choices of a string).
    pub fn constraints(&self) -> String {
        match &self.slot {
            Slot::Choice { choices, .. } => format!("one of: {}", choices.join(", ")),
            _ => String::new(),
        }
    }

    /// What `describe_parameters` says of it.
    pub fn descriptor(&self) -> Descriptor {
        Descriptor {
            description: self.long_description(),
            constraints: self.constraints(),
            read_only: self.read_only,
            range: self.range,
        }
    }

    /// The description with the unit and range, as `describe_parameters`
    /// and `--help` show it.
    pub fn long_description(&self) -> String {
        let mut s = self.description.to_string();
        if !self.unit.is_empty() {
            let _ = write!(s, " Unit: {}.", self.unit);
        }
        if self.range != Range::None {
            let _ = write!(s, " Range {}.", self.range.text());
        }
        if self.read_only {
            s.push_str(" Read-only: set it at start-up.");
        }
        s
    }
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// A node configuration described by a parameter table.
pub trait ParamTable: Clone + Default + 'static {
    /// Every parameter, in the order of the parameter file and `--help`.
    fn specs() -> &'static [ParamSpec<Self>];

    /// The rules that involve several parameters (or more than a range).
    ///
    /// # Errors
    /// The first rule that fails, as a sentence.
    fn validate(&self) -> Result<(), ParamError>;

    /// The spec of `name`.
    fn spec(name: &str) -> Option<&'static ParamSpec<Self>> {
        Self::specs().iter().find(|s| s.name == name)
    }

    /// Every parameter with its value in this configuration.
    fn declarations(&self) -> Vec<(&'static str, ParamValue)> {
        Self::specs()
            .iter()
            .map(|s| (s.name, s.get(self)))
            .collect()
    }

    /// Sets one parameter after checking its type and range; call
    /// [`validate`](Self::validate) once all are set (start-up overrides
    /// are only valid together).
    ///
    /// # Errors
    /// Unknown name, wrong type or out of range.
    fn assign(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
        Self::spec(name)
            .ok_or_else(|| ParamError::Unknown(name.to_string()))?
            .set(self, value)
    }

    /// This configuration with one parameter changed, if the result is
    /// valid as a whole.
    ///
    /// # Errors
    /// As [`assign`](Self::assign) and [`validate`](Self::validate).
    fn with(&self, name: &str, value: &ParamValue) -> Result<Self, ParamError> {
        self.with_all(&[(name.to_string(), value.clone())])
    }

    /// This configuration with every change applied, if the result is valid
    /// as a whole: checked on the combined configuration, so changes that
    /// are valid only together are accepted, and nothing changes otherwise.
    ///
    /// # Errors
    /// The first change that cannot be taken, or the first rule the combined
    /// configuration breaks.
    fn with_all(&self, changes: &[(String, ParamValue)]) -> Result<Self, ParamError> {
        let mut next = self.clone();
        for (name, value) in changes {
            next.assign(name, value)?;
        }
        next.validate()?;
        Ok(next)
    }
}

/// The parameter file of a node, generated from its table: a header,
/// `<node>: ros__parameters:` and every parameter with its default and a
/// comment (description, unit, range). `msg_config/*.yaml` are these files
/// (a test keeps them so).
pub fn render_params_file<C: ParamTable>(header: &str, node_name: &str) -> String {
    render_params_file_of(header, node_name, &C::default())
}

/// As [`render_params_file`], with the values of `values` (a file that
/// sets some parameters away from their defaults).
pub fn render_params_file_of<C: ParamTable>(header: &str, node_name: &str, values: &C) -> String {
    let mut out = String::new();
    for line in header.lines() {
        let _ = writeln!(out, "#{}{line}", if line.is_empty() { "" } else { " " });
    }
    let _ = writeln!(out, "/**/{node_name}:");
    let _ = writeln!(out, "  ros__parameters:");
    for s in C::specs() {
        if let Some(section) = s.section {
            let _ = writeln!(out, "\n    # --- {section} ---");
        }
        // Words of the description, then each fact whole.
        let mut atoms: Vec<String> = s
            .description
            .split_whitespace()
            .map(str::to_string)
            .collect();
        if !s.unit.is_empty() {
            atoms.push(format!("[{}]", s.unit));
        }
        if s.range != Range::None {
            atoms.push(format!("range {}", s.range.text()));
        }
        let c = s.constraints();
        if !c.is_empty() {
            atoms.push(format!("({c})"));
        }
        if s.read_only {
            atoms.push("(start-up only)".to_string());
        }
        for line in wrap(&atoms, 76) {
            let _ = writeln!(out, "    # {line}");
        }
        match s.get(values) {
            // rcl's YAML parser cannot type an empty sequence: leave the
            // line commented, the default applies.
            ParamValue::DoubleArray(v) if v.is_empty() => {
                let _ = writeln!(out, "    # {}: []   (empty by default)", s.name);
            }
            // A bare `name:` is YAML null, not an empty string.
            ParamValue::String(v) if v.is_empty() => {
                let _ = writeln!(out, "    {}: \"\"", s.name);
            }
            v => {
                let _ = writeln!(out, "    {}: {v}", s.name);
            }
        }
    }
    let _ = writeln!(
        out,
        "\n    # --- ROS ---\n    # {USE_SIM_TIME_DESCRIPTION}\n    use_sim_time: false"
    );
    out
}

/// What `use_sim_time`, which every node has, does.
pub const USE_SIM_TIME_DESCRIPTION: &str =
    "Node time from /clock (rosgraph_msgs/Clock) instead of the wall clock.";

/// `atoms` joined by spaces in lines of at most `width` characters, never
/// broken inside an atom (a longer atom stands alone).
fn wrap(atoms: &[String], width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in atoms {
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// `text` in lines of at most `width` characters, broken at spaces.
pub fn wrap_text(text: &str, width: usize) -> Vec<String> {
    let words: Vec<String> = text.split_whitespace().map(str::to_string).collect();
    wrap(&words, width)
}

/// The parameters section of a node's `--help`.
pub fn render_help<C: ParamTable>() -> String {
    let mut out = String::new();
    let defaults = C::default();
    for s in C::specs() {
        let mut facts = vec![
            s.type_text()
                .trim_start_matches("a ")
                .trim_start_matches("an ")
                .to_string(),
            format!("default {}", s.get(&defaults)),
        ];
        if !s.unit.is_empty() {
            facts.push(s.unit.to_string());
        }
        if s.range != Range::None {
            facts.push(s.range.text());
        }
        let c = s.constraints();
        if !c.is_empty() {
            facts.push(c);
        }
        if s.read_only {
            facts.push("start-up only".to_string());
        }
        let _ = writeln!(out, "  {} ({})", s.name, facts.join("; "));
        for line in wrap_text(s.description, 82) {
            let _ = writeln!(out, "      {line}");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Clone, PartialEq)]
    struct Demo {
        gain: f64,
        mode: String,
    }

    impl Default for Demo {
        fn default() -> Self {
            Demo {
                gain: 2.0,
                mode: "a".into(),
            }
        }
    }

    static DEMO: &[ParamSpec<Demo>] = &[
        ParamSpec {
            name: "gain",
            unit: "1/s",
            description: "A gain.",
            range: Range::float(0.0, 10.0),
            read_only: false,
            section: Some("Gains"),
            slot: Slot::Double(|c| &mut c.gain),
        },
        ParamSpec {
            name: "mode",
            unit: "",
            description: "A mode.",
            range: Range::None,
            read_only: true,
            section: None,
            slot: Slot::Choice {
                choices: &["a", "b"],
                get: |c| c.mode.clone(),
                set: |c, s| {
                    c.mode = s.to_string();
                    Ok(())
                },
            },
        },
    ];

    impl ParamTable for Demo {
        fn specs() -> &'static [ParamSpec<Self>] {
            DEMO
        }

        fn validate(&self) -> Result<(), ParamError> {
            if self.mode == "b" && self.gain > 5.0 {
                return Err(ParamError::Invalid("mode b needs gain <= 5".into()));
            }
            Ok(())
        }
    }

    #[test]
    fn types_ranges_and_choices_are_checked() {
        let mut d = Demo::default();
        d.assign("gain", &ParamValue::Integer(3)).unwrap();
        assert_eq!(d.gain, 3.0);
        let e = d.assign("gain", &ParamValue::Double(11.0)).unwrap_err();
        assert_eq!(e.to_string(), "gain = 11.0 must lie in [0, 10] 1/s");
        let e = d
            .assign("gain", &ParamValue::String("x".into()))
            .unwrap_err();
        assert_eq!(e.to_string(), "gain must be a double, got string");
        let e = d
            .assign("mode", &ParamValue::String("c".into()))
            .unwrap_err();
        assert_eq!(e.to_string(), "mode `c` must be one of a, b");
        assert!(matches!(
            d.assign("nope", &ParamValue::Bool(true)),
            Err(ParamError::Unknown(_))
        ));
    }

    /// Changes valid only together are taken together; an invalid set
    /// changes nothing.
    #[test]
    fn with_all_checks_the_combined_configuration() {
        let d = Demo {
            gain: 8.0,
            ..Demo::default()
        };
        let b = ParamValue::String("b".into());
        assert!(d.with("mode", &b).is_err());
        let both = d
            .with_all(&[
                ("mode".into(), b.clone()),
                ("gain".into(), ParamValue::Double(4.0)),
            ])
            .unwrap();
        assert_eq!((both.gain, both.mode.as_str()), (4.0, "b"));
        assert!(d
            .with_all(&[
                ("gain".into(), ParamValue::Double(4.0)),
                ("gain".into(), ParamValue::Double(-1.0))
            ])
            .is_err());
    }

    #[test]
    fn files_and_help_come_from_the_table() {
        let f = render_params_file::<Demo>("Demo node.", "demo");
        assert!(
            f.starts_with("# Demo node.\n/**/demo:\n  ros__parameters:\n\n    # --- Gains ---\n"),
            "{f}"
        );
        assert!(
            f.contains("    # A gain. [1/s] range [0, 10]\n    gain: 2.0\n"),
            "{f}"
        );
        assert!(
            f.contains("    # A mode. (one of: a, b) (start-up only)\n    mode: a\n"),
            "{f}"
        );
        let atoms = ["aa", "bb", "[c, d]"].map(String::from);
        assert_eq!(wrap(&atoms, 6), vec!["aa bb", "[c, d]"]);
        let h = render_help::<Demo>();
        assert!(
            h.contains("  gain (double; default 2.0; 1/s; [0, 10])\n      A gain.\n"),
            "{h}"
        );
    }
}
