//! What a model or system file gives as defaults: its `[simulate]` table (read by the Python
//! layer as `poincare simulate` reads it) and, for a system file, its `[design]` options.

use poincare_nlcontrol::DesignOptions;
use pyo3::prelude::*;

use crate::errors::ControlError;

/// A file's defaults; empty for objects built in Python.
#[derive(Clone, Default)]
pub(crate) struct FileDefaults {
    /// The `[simulate]` table as JSON, when the file has one.
    pub simulate: Option<String>,
    /// The `[design]` options (with the top-level `point` and `eta`).
    pub design: DesignOptions,
    /// The `[design]` table's `method`.
    pub method: Option<String>,
    /// For a system from a constrained model, its position constraints by name
    /// ([`SystemFile::constraint_residuals`](poincare_nlcontrol::SystemFile::constraint_residuals)):
    /// runs start on them.
    pub constraints: Vec<(String, poincare_cas::Expr)>,
}

impl FileDefaults {
    /// The `[simulate]` table of a TOML text (none for URDF or a text that is no TOML table).
    pub(crate) fn of_model_text(text: &str, urdf: bool) -> FileDefaults {
        let simulate = if urdf {
            None
        } else {
            toml::from_str::<toml::Table>(text)
                .ok()
                .and_then(|t| t.get("simulate").and_then(|v| serde_json::to_string(v).ok()))
        };
        FileDefaults { simulate, ..FileDefaults::default() }
    }

    /// The defaults of a system file: its `[simulate]` table and `[design]` options.
    pub(crate) fn of_system_file(
        file: &poincare_nlcontrol::SystemFile,
        name: &str,
    ) -> PyResult<FileDefaults> {
        let simulate = match &file.simulate {
            Some(v) => Some(
                serde_json::to_string(v)
                    .map_err(|e| ControlError::new_err(format!("{name} [simulate]: {e}")))?,
            ),
            None => None,
        };
        let design = file.design_options(None).map_err(|e| ControlError::new_err(format!("{name}: {e}")))?;
        let constraints =
            file.constraint_residuals().map_err(|e| ControlError::new_err(format!("{name}: {e}")))?;
        Ok(FileDefaults { simulate, design, method: file.design_method().map(str::to_string), constraints })
    }

    /// The `[simulate]` table as a Python dict (`None` without one).
    pub(crate) fn simulate_table(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        match &self.simulate {
            Some(text) => Ok(py.import("json")?.call_method1("loads", (text,))?.unbind()),
            None => Ok(py.None()),
        }
    }

    /// The design defaults as JSON (for pickling).
    pub(crate) fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&(&self.simulate, &self.design, &self.method, &self.constraints))
            .map_err(|e| ControlError::new_err(format!("the system's file defaults: {e}")))
    }

    /// The defaults from [`FileDefaults::to_json`].
    pub(crate) fn from_json(text: &str) -> PyResult<FileDefaults> {
        let (simulate, design, method, constraints) = serde_json::from_str(text)
            .map_err(|e| ControlError::new_err(format!("the system's file defaults: {e}")))?;
        Ok(FileDefaults { simulate, design, method, constraints })
    }
}
