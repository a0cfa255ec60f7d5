//! The one plugin registry: functions, joint kinds and designs are each a [`Registry`] of
//! entries that plugin crates submit through `inventory`, looked up by name.
//!
//! An entry carries the [`Site`] that registered it (module, file and line, recorded by the
//! registration macros: [`register_function!`](crate::register_function),
//! `poincare_multibody::register_joint_kind!`, `poincare_nlcontrol::register_design!`). A
//! name registered twice is refused on lookup with an error naming both sites, and only that
//! name: the other entries stay usable. An unknown name is answered with the sorted list of
//! the known ones.
//!
//! ```
//! use poincare_cas::{Entry, Registry, RegistryError, Site};
//!
//! let here = |line| Site { module: "demo", file: "demo.rs", line };
//! let reg = Registry::new([
//!     Entry { name: "b", item: 2, site: here(1) },
//!     Entry { name: "a", item: 1, site: here(2) },
//!     Entry { name: "b", item: 3, site: here(3) },
//! ]);
//! assert_eq!(reg.get("a"), Ok(&1));
//! assert_eq!(reg.names(), vec!["a", "b"]);
//! assert!(matches!(reg.get("b"), Err(RegistryError::Duplicate { .. })));
//! let Err(RegistryError::Unknown { known, .. }) = reg.get("c") else { panic!() };
//! assert_eq!(known, "a, b");
//! ```
//!
//! A plugin crate must be referenced from the final binary (`use my_plugins as _;`), or the
//! linker may drop its registrations.

use std::fmt;

use thiserror::Error;

/// Where a registration was written: the module, file and line of the registration macro's
/// call (its `module_path!()`, `file!()` and `line!()`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Site {
    /// The registering module (`my_crate::joints`).
    pub module: &'static str,
    /// The source file.
    pub file: &'static str,
    /// The 1-based line.
    pub line: u32,
}

impl fmt::Display for Site {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({}:{})", self.module, self.file, self.line)
    }
}

/// The [`Site`] of the macro call that expands to it (used by the registration macros).
#[doc(hidden)]
#[macro_export]
macro_rules! __registration_site {
    () => {
        $crate::Site { module: ::core::module_path!(), file: ::core::file!(), line: ::core::line!() }
    };
}

/// One registered item under its name, with the site that registered it.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry<T> {
    /// The name it is looked up by.
    pub name: &'static str,
    /// The item.
    pub item: T,
    /// Who registered it.
    pub site: Site,
}

/// A failed lookup in a [`Registry`].
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum RegistryError {
    /// No entry has the name.
    #[error("unknown name `{name}` (known: {known})")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The known names, sorted and comma separated.
        known: String,
    },
    /// Two plugins registered the name (the first two sites, in order).
    #[error("`{name}` is registered twice: by {first} and by {second}")]
    Duplicate {
        /// The name.
        name: String,
        /// One registrant.
        first: Site,
        /// The other.
        second: Site,
    },
}

/// Named entries sorted by name (then by site), built once from the submitted registrations.
#[derive(Clone, Debug)]
pub struct Registry<T> {
    entries: Vec<Entry<T>>,
}

impl<T> Registry<T> {
    /// A registry of `entries`, in any order; duplicates are kept and refused on lookup.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Entry, Registry, Site};
    /// let site = Site { module: "demo", file: "demo.rs", line: 1 };
    /// let reg = Registry::new([Entry { name: "one", item: 1, site }]);
    /// assert_eq!(reg.get("one"), Ok(&1));
    /// ```
    pub fn new(entries: impl IntoIterator<Item = Entry<T>>) -> Registry<T> {
        let mut entries: Vec<Entry<T>> = entries.into_iter().collect();
        entries.sort_by(|a, b| (a.name, a.site).cmp(&(b.name, b.site)));
        Registry { entries }
    }

    /// The index (into [`Registry::entries`]) of the one entry called `name`.
    ///
    /// # Errors
    /// [`RegistryError::Unknown`] with the known names, [`RegistryError::Duplicate`] naming
    /// two registrants when several entries share the name.
    pub fn index_of(&self, name: &str) -> Result<usize, RegistryError> {
        let start = self.entries.partition_point(|e| e.name < name);
        let same = self.entries[start..].iter().take_while(|e| e.name == name).count();
        match same {
            0 => Err(RegistryError::Unknown { name: name.to_string(), known: self.names().join(", ") }),
            1 => Ok(start),
            _ => Err(RegistryError::Duplicate {
                name: name.to_string(),
                first: self.entries[start].site,
                second: self.entries[start + 1].site,
            }),
        }
    }

    /// The item called `name`.
    ///
    /// # Errors
    /// As [`Registry::index_of`].
    pub fn get(&self, name: &str) -> Result<&T, RegistryError> {
        self.index_of(name).map(|i| &self.entries[i].item)
    }

    /// Every entry, sorted by name then site (a duplicated name appears once per registrant).
    pub fn entries(&self) -> &[Entry<T>] {
        &self.entries
    }

    /// The distinct names, sorted (duplicated names included once).
    pub fn names(&self) -> Vec<&'static str> {
        let mut names: Vec<&'static str> = self.entries.iter().map(|e| e.name).collect();
        names.dedup();
        names
    }

    /// One [`RegistryError::Duplicate`] per name registered more than once.
    pub fn duplicates(&self) -> Vec<RegistryError> {
        self.names().into_iter().filter_map(|n| self.index_of(n).err()).collect()
    }
}
