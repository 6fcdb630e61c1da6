//! The models of the workspace: every `modelDescription/*.xml`, read and checked by the
//! same code as build.rs.

use std::path::{Path, PathBuf};

use crate::description::{self, BaseType, Checked, Variable};
use crate::Result;

pub struct Model {
    /// `modelDescription/<modelIdentifier>.xml`, relative to the workspace root, with `/`.
    pub rel_path: String,
    /// The file, byte for byte (it goes into the FMU unchanged).
    pub xml: Vec<u8>,
    pub md: Checked,
}

impl Model {
    pub fn id(&self) -> &str {
        &self.md.model_identifier
    }

    /// The start value of variable `i` as the XML spells it (`"1200"`, `"true"`), with the
    /// item name appended for an enumeration; empty if there is none.
    pub fn start_text(&self, i: usize) -> String {
        let sv = &self.md.raw.model_variables.variables[i];
        let attrs =
            [&sv.real, &sv.integer, &sv.boolean, &sv.string, &sv.enumeration].into_iter().find_map(|a| a.as_ref());
        let raw = attrs.and_then(|a| a.start.as_deref()).unwrap_or("").trim().to_string();
        let v = &self.md.variables[i];
        if v.base_type == BaseType::Enumeration {
            if let Some(s) = v.start {
                if let Some((name, _)) = v.items.iter().find(|(_, value)| *value as f64 == s) {
                    return format!("{raw} ({name})");
                }
            }
        }
        raw
    }

    /// `(index, variable)` pairs of the variables whose causality is in `causalities`, in
    /// XML order; the index is the 1-based one of ModelStructure.
    pub fn with_causality<'a>(
        &'a self,
        causalities: &'a [&'a str],
    ) -> impl Iterator<Item = (usize, &'a Variable)> + 'a {
        self.md.variables.iter().enumerate().filter(move |(_, v)| causalities.contains(&v.causality.as_str()))
    }
}

/// A number without noise: `1200`, `0.1`, `1e-6`.
pub fn fmt_num(x: f64) -> String {
    if x.is_finite() && x.fract() == 0.0 && x.abs() < 1e15 {
        format!("{x}")
    } else {
        format!("{x:?}")
    }
}

/// Reads, checks and sorts (by file name) every `modelDescription/*.xml` under `root`,
/// with the checks of build.rs.
pub fn load_all(root: &Path) -> Result<Vec<Model>> {
    let dir = root.join("modelDescription");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("cannot read {}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    paths.sort();
    if paths.is_empty() {
        return Err(format!("no modelDescription/*.xml under {}", root.display()).into());
    }
    paths.iter().map(|p| load(p)).collect()
}

fn load(path: &Path) -> Result<Model> {
    let fail = |e: String| format!("{}: {e}", path.display());
    let xml = std::fs::read(path).map_err(|e| fail(e.to_string()))?;
    let text = std::str::from_utf8(&xml).map_err(|e| fail(format!("not UTF-8: {e}")))?;
    let md = description::parse(text).map_err(fail)?;
    description::check_const_names(&md.variables).map_err(fail)?;
    let stem = path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
    if stem != md.model_identifier {
        return Err(fail(format!("file name '{stem}' differs from modelIdentifier '{}'", md.model_identifier)).into());
    }
    let file = path.file_name().unwrap_or_default().to_string_lossy();
    Ok(Model { rel_path: format!("modelDescription/{file}"), xml, md })
}
