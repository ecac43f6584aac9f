//! A run's history in memory: the columns of `history.csv`, typed, one entry per
//! written step (docs/scene-format.md, "history.csv"). The CSV file and this table
//! are filled from the same rows ([`Value`]), so they hold the same numbers.

use crate::contact::ContactState;
use crate::io::output::fmt_f64;

/// One entry of a history row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Number(f64),
    /// A count (`contacts.open`, `contacts.stick`, `contacts.slip`).
    Count(usize),
    State(ContactState),
}

impl Value {
    /// The text `history.csv` holds: floats in their shortest round-trip form.
    pub(crate) fn to_csv(self) -> String {
        match self {
            Self::Number(x) => fmt_f64(x),
            Self::Count(n) => n.to_string(),
            Self::State(s) => s.as_str().into(),
        }
    }
}

/// One column of the history.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Times, forces, gaps, displacements, energies; counts as exact floats.
    Numbers(Vec<f64>),
    /// A contact's state (`<contact>.state`).
    States(Vec<ContactState>),
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Self::Numbers(v) => v.len(),
            Self::States(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn push(&mut self, value: Value) {
        match (self, value) {
            (Self::Numbers(v), Value::Number(x)) => v.push(x),
            (Self::Numbers(v), Value::Count(n)) => v.push(n as f64),
            (Self::States(v), Value::State(s)) => v.push(s),
            (column, value) => unreachable!("a {value:?} in the column {column:?}"),
        }
    }

    fn of(value: Value) -> Self {
        match value {
            Value::State(_) => Self::States(Vec::new()),
            Value::Number(_) | Value::Count(_) => Self::Numbers(Vec::new()),
        }
    }
}

/// The history of a run, column by column, with `history.csv`'s names.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct History {
    names: Vec<String>,
    columns: Vec<Column>,
}

impl History {
    /// An empty history with these column names.
    pub(crate) fn new(names: Vec<String>) -> Self {
        Self {
            names,
            columns: Vec::new(),
        }
    }

    /// Appends one row; its entries follow [`History::names`].
    pub(crate) fn push(&mut self, row: &[Value]) {
        assert_eq!(
            row.len(),
            self.names.len(),
            "a history row of the wrong width"
        );
        if self.columns.is_empty() {
            self.columns = row.iter().map(|&v| Column::of(v)).collect();
        }
        for (column, &value) in self.columns.iter_mut().zip(row) {
            column.push(value);
        }
    }

    /// Column names, in `history.csv`'s order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of rows (written steps).
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Column::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        let i = self.names.iter().position(|n| n == name)?;
        self.columns.get(i)
    }

    /// The numeric column called `name` (`None` if absent or a state column).
    pub fn numbers(&self, name: &str) -> Option<&[f64]> {
        match self.column(name)? {
            Column::Numbers(v) => Some(v),
            Column::States(_) => None,
        }
    }

    /// The state column called `name` (`None` if absent or numeric).
    pub fn states(&self, name: &str) -> Option<&[ContactState]> {
        match self.column(name)? {
            Column::States(v) => Some(v),
            Column::Numbers(_) => None,
        }
    }

    /// `(name, column)` pairs in order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &Column)> {
        self.names.iter().map(String::as_str).zip(&self.columns)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_become_typed_columns() {
        let mut h = History::new(vec!["t".into(), "c.state".into(), "contacts.open".into()]);
        assert!(h.is_empty());
        h.push(&[
            Value::Number(0.0),
            Value::State(ContactState::Open),
            Value::Count(2),
        ]);
        h.push(&[
            Value::Number(0.5),
            Value::State(ContactState::Slip),
            Value::Count(0),
        ]);
        assert_eq!(h.len(), 2);
        assert_eq!(h.numbers("t"), Some(&[0.0, 0.5][..]));
        assert_eq!(
            h.states("c.state"),
            Some(&[ContactState::Open, ContactState::Slip][..])
        );
        assert_eq!(h.numbers("contacts.open"), Some(&[2.0, 0.0][..]));
        assert_eq!(h.numbers("c.state"), None);
        assert_eq!(h.column("missing"), None);
    }

    #[test]
    fn csv_text_round_trips() {
        for x in [0.1, -1.0 / 3.0, 1e-300, 6.02e23, 0.0] {
            let text = Value::Number(x).to_csv();
            assert_eq!(text.parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
        assert_eq!(Value::Count(3).to_csv(), "3");
        assert_eq!(Value::State(ContactState::Stick).to_csv(), "stick");
    }
}
