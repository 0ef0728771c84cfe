//! Choices written by name, in scene files and on the command line: one macro,
//! [`named_enum!`], for every such enum, and "did you mean" for typos.

use std::fmt;

/// A name that is none of a choice's names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownName {
    what: &'static str,
    found: String,
    names: &'static [&'static str],
}

impl UnknownName {
    /// `found` is not one of the `names` of a `what`.
    pub fn new(what: &'static str, found: &str, names: &'static [&'static str]) -> Self {
        UnknownName {
            what,
            found: found.to_string(),
            names,
        }
    }

    /// The message without the hint.
    pub fn message(&self) -> String {
        let list: Vec<String> = self.names.iter().map(|n| format!("`{n}`")).collect();
        format!(
            "unknown {} `{}`, expected one of {}",
            self.what,
            self.found,
            list.join(", ")
        )
    }

    /// The nearest name, as "did you mean `x`?".
    pub fn hint(&self) -> Option<String> {
        suggest(&self.found, self.names.iter().copied())
    }

    /// The message with its hint marked for scene diagnostics ([`with_hint`]).
    pub fn hinted(&self) -> String {
        with_hint(self.message(), self.hint())
    }
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message())?;
        match self.hint() {
            Some(h) => write!(f, "; {h}"),
            None => Ok(()),
        }
    }
}

impl std::error::Error for UnknownName {}

/// Marks the hint in a message carried through serde's plumbing, so a scene diagnostic can
/// show it as help.
pub const HINT_MARK: &str = " | hint: ";

/// Joins a message and a hint for transport through a serde custom error.
pub fn with_hint(message: impl fmt::Display, hint: Option<String>) -> String {
    match hint {
        Some(h) => format!("{message}{HINT_MARK}{h}"),
        None => message.to_string(),
    }
}

/// "did you mean `c`?" for the candidate nearest to `found` (case-insensitive), when it is
/// close enough to be a typo.
pub fn suggest<'a>(found: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let found_lower = found.to_lowercase();
    candidates
        .into_iter()
        .map(|c| (edit_distance(&found_lower, &c.to_lowercase()), c))
        .filter(|(d, c)| *d <= (c.chars().count().max(2) / 2).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| format!("did you mean `{c}`?"))
}

/// Edit distance counting an adjacent transposition as one edit (optimal string alignment), so
/// `fsp` is one edit from `fps`.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}

/// Defines an enum chosen by name: `NAMES`, `as_str`, `FromStr` (for the command line, with
/// "did you mean"), `Display`, and serde as the name (scene files write it as a string in both
/// RON and TOML). Extra accepted spellings follow a name after `|`. Derives are the caller's.
#[macro_export]
macro_rules! named_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident ($what:literal) {
            $($(#[$vmeta:meta])* $variant:ident = $text:literal $(| $alias:literal)*),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $($(#[$vmeta])* $variant),+
        }

        impl $name {
            /// The accepted names.
            pub const NAMES: &'static [&'static str] = &[$($text),+];

            /// The name.
            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }
        }

        impl ::std::str::FromStr for $name {
            type Err = $crate::names::UnknownName;
            fn from_str(s: &str) -> ::std::result::Result<Self, Self::Err> {
                match s {
                    $($text $(| $alias)* => Ok($name::$variant),)+
                    _ => Err($crate::names::UnknownName::new($what, s, Self::NAMES)),
                }
            }
        }

        impl ::std::fmt::Display for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl ::serde::Serialize for $name {
            fn serialize<S: ::serde::Serializer>(&self, s: S) -> ::std::result::Result<S::Ok, S::Error> {
                s.serialize_str(self.as_str())
            }
        }

        impl<'de> ::serde::Deserialize<'de> for $name {
            fn deserialize<D: ::serde::Deserializer<'de>>(d: D) -> ::std::result::Result<Self, D::Error> {
                let s = <String as ::serde::Deserialize>::deserialize(d)?;
                s.parse()
                    .map_err(|e: $crate::names::UnknownName| <D::Error as ::serde::de::Error>::custom(e.hinted()))
            }
        }
    };
}
pub use named_enum;

#[cfg(test)]
// The macro makes `NAMES` and `as_str` public, which a test-only enum cannot export.
#[allow(unreachable_pub)]
mod tests {
    use super::*;

    named_enum!(
        /// A test choice.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        enum Fruit("fruit") {
            /// An apple.
            Apple = "apple" | "pomme",
            /// A pear.
            Pear = "pear",
        }
    );

    #[test]
    fn names_parse_print_and_suggest() {
        assert_eq!("apple".parse::<Fruit>(), Ok(Fruit::Apple));
        assert_eq!("pomme".parse::<Fruit>(), Ok(Fruit::Apple));
        assert_eq!(Fruit::Pear.to_string(), "pear");
        let e = "paer".parse::<Fruit>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown fruit `paer`, expected one of `apple`, `pear`; did you mean `pear`?"
        );
        assert!(e.hinted().ends_with(" | hint: did you mean `pear`?"));
        assert_eq!(suggest("xyzzy", ["apple"]), None);
    }
}
