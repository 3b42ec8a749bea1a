//! The profile reference (`docs/profiles.md`), generated from the `///` comments of the raw
//! sections in `raw.rs`, so each key is explained once, next to its type. A plain line parser of
//! that one file (its layout is `pub struct`/`pub enum` blocks of `pub field: Type,` lines); a
//! test compares the rendered text with the committed file.

#![warn(missing_docs)]

/// The source the reference is read from, embedded so the library needs no file access.
const RAW_SOURCE: &str = include_str!("raw.rs");

/// One key of a profile section as `raw.rs` declares it.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldDoc {
    /// Dotted TOML path, e.g. `grasp.close_force_n`.
    pub path: String,
    /// Rust type as written (`f64`, `Option<f64>`, `[f64; 3]`, …).
    pub rust_type: String,
    /// The `///` text, lines joined with spaces (empty when undocumented).
    pub doc: String,
    /// `None` when required; `Some(text)` saying the default when the key may be left out.
    pub default: Option<String>,
}

/// A declared struct or enum: its doc, fields (or variants) and serde renaming.
#[derive(Debug, Clone, Default)]
struct Item {
    doc: String,
    is_enum: bool,
    rename_all: Option<String>,
    members: Vec<Member>,
}

#[derive(Debug, Clone, Default)]
struct Member {
    name: String,
    ty: String,
    doc: String,
    attrs: String,
}

/// Every struct and enum of `raw.rs`, by name.
fn parse(src: &str) -> std::collections::BTreeMap<String, Item> {
    let mut items = std::collections::BTreeMap::new();
    let mut doc: Vec<String> = Vec::new();
    let mut attrs = String::new();
    let mut current: Option<(String, Item)> = None;
    for line in src.lines() {
        let t = line.trim();
        if let Some(d) = t.strip_prefix("///") {
            doc.push(d.trim().to_string());
        } else if t.starts_with("#[") {
            attrs.push_str(t);
        } else if let Some((name, is_enum)) = item_header(t) {
            let rename_all = quoted_after(&attrs, "rename_all = ");
            let item = Item {
                doc: doc.join(" "),
                is_enum,
                rename_all,
                members: Vec::new(),
            };
            current = Some((name, item));
            doc.clear();
            attrs.clear();
        } else if t == "}" {
            if let Some((name, item)) = current.take() {
                items.insert(name, item);
            }
            doc.clear();
            attrs.clear();
        } else if let Some((_, item)) = current.as_mut() {
            if let Some(m) = member(t, item.is_enum) {
                let (name, ty) = m;
                item.members.push(Member {
                    name,
                    ty,
                    doc: doc.join(" "),
                    attrs: attrs.clone(),
                });
            }
            doc.clear();
            attrs.clear();
        } else {
            doc.clear();
            attrs.clear();
        }
    }
    items
}

/// `pub struct X {` or `pub enum X {` → (X, is_enum).
fn item_header(t: &str) -> Option<(String, bool)> {
    let (rest, is_enum) = if let Some(r) = t.strip_prefix("pub struct ") {
        (r, false)
    } else if let Some(r) = t.strip_prefix("pub enum ") {
        (r, true)
    } else {
        return None;
    };
    let name = rest.strip_suffix('{')?.trim();
    Some((name.to_string(), is_enum))
}

/// A field `pub name: Type,` (struct) or a variant `Name,` (enum).
fn member(t: &str, is_enum: bool) -> Option<(String, String)> {
    if is_enum {
        let v = t.strip_suffix(',')?;
        return v
            .chars()
            .all(|c| c.is_ascii_alphanumeric())
            .then(|| (v.to_string(), String::new()));
    }
    let rest = t.strip_prefix("pub ")?.strip_suffix(',')?;
    let (name, ty) = rest.split_once(':')?;
    Some((name.trim().to_string(), ty.trim().to_string()))
}

/// The string in `key"…"` inside `s`.
fn quoted_after(s: &str, key: &str) -> Option<String> {
    let start = s.find(key)? + key.len();
    let rest = s[start..].strip_prefix('"')?;
    Some(rest[..rest.find('"')?].to_string())
}

/// The literal a `fn name() -> T { value }` in `src` returns.
fn default_fn_value(src: &str, name: &str) -> Option<String> {
    let start = src.find(&format!("fn {name}()"))?;
    let body = &src[start..];
    let open = body.find('{')? + 1;
    let close = body.find('}')?;
    Some(body[open..close].trim().to_string())
}

/// What leaving the key out means, from its serde attributes and type.
fn default_text(m: &Member, src: &str) -> Option<String> {
    if let Some(f) = quoted_after(&m.attrs, "default = ") {
        return Some(default_fn_value(src, &f).unwrap_or(f));
    }
    if m.ty.starts_with("Option<") {
        return Some("absent".to_string());
    }
    if m.attrs.contains("default") {
        let d = match m.ty.as_str() {
            "bool" => "false",
            "f64" => "0",
            _ => "the type's default",
        };
        return Some(d.to_string());
    }
    None
}

/// The struct a field's type names, looking through `Option<…>`.
fn inner_type(ty: &str) -> &str {
    ty.strip_prefix("Option<")
        .and_then(|t| t.strip_suffix('>'))
        .unwrap_or(ty)
}

/// Every key of a profile, depth first from `RawProfile`, sections by their TOML path.
pub fn fields() -> Vec<FieldDoc> {
    let items = parse(RAW_SOURCE);
    let mut out = Vec::new();
    walk(&items, "RawProfile", "", &mut out);
    out
}

fn walk(
    items: &std::collections::BTreeMap<String, Item>,
    name: &str,
    prefix: &str,
    out: &mut Vec<FieldDoc>,
) {
    let Some(item) = items.get(name) else { return };
    for m in &item.members {
        let path = if prefix.is_empty() {
            m.name.clone()
        } else {
            format!("{prefix}.{}", m.name)
        };
        let inner = inner_type(&m.ty);
        match items.get(inner) {
            Some(sub) if !sub.is_enum => {
                out.push(FieldDoc {
                    path: path.clone(),
                    rust_type: m.ty.clone(),
                    doc: m.doc.clone(),
                    default: default_text(m, RAW_SOURCE),
                });
                walk(items, inner, &path, out);
            }
            _ => out.push(FieldDoc {
                path,
                rust_type: m.ty.clone(),
                doc: m.doc.clone(),
                default: default_text(m, RAW_SOURCE),
            }),
        }
    }
}

/// The TOML form of a Rust field type, for the reference table.
fn toml_type(ty: &str, items: &std::collections::BTreeMap<String, Item>) -> String {
    let inner = inner_type(ty);
    if let Some(e) = items.get(inner).filter(|i| i.is_enum) {
        let values: Vec<String> = e
            .members
            .iter()
            .map(|v| format!("`\"{}\"`", serde_name(&v.name, e.rename_all.as_deref())))
            .collect();
        return format!("one of {}", values.join(", "));
    }
    match inner {
        "f64" => "number".to_string(),
        "u32" | "u64" => "integer".to_string(),
        "bool" => "true / false".to_string(),
        "String" => "string".to_string(),
        "Vec<String>" => "array of strings".to_string(),
        t if t.starts_with('[') => {
            let (elem, n) = t
                .trim_matches(|c| c == '[' || c == ']')
                .split_once(';')
                .unwrap_or((t, "?"));
            let elem = if elem.trim() == "String" {
                "strings"
            } else {
                "numbers"
            };
            format!("array of {} {elem}", n.trim())
        }
        t => format!("`{t}`"),
    }
}

/// A variant's name as serde writes it under `rename_all`.
fn serde_name(variant: &str, rename_all: Option<&str>) -> String {
    match rename_all {
        Some("snake_case") => {
            let mut s = String::new();
            for (i, c) in variant.chars().enumerate() {
                if c.is_uppercase() && i > 0 {
                    s.push('_');
                }
                s.push(c.to_ascii_lowercase());
            }
            s
        }
        _ => variant.to_lowercase(),
    }
}

/// `docs/profiles.md`: one table per section, one row per key.
pub fn render() -> String {
    let items = parse(RAW_SOURCE);
    let mut s = String::from(
        "# Profile reference\n\n\
         <!-- Generated from the `///` comments of src/profile/raw.rs; do not edit by hand.\n     \
         Regenerate: FFPICK_BLESS=1 cargo test --test cli docs:: -->\n\n\
         A profile is one TOML file (`profiles/*.toml`); `ffpick check FILE` validates it and prints\n\
         it fully resolved. Unknown keys are refused. A key with a default may be left out.\n",
    );
    let mut sections: Vec<(String, String)> = Vec::new();
    collect_sections(&items, "RawProfile", "", &mut sections);
    for (path, struct_name) in sections {
        let item = &items[&struct_name];
        s.push_str(&format!("\n## `[{path}]`\n\n"));
        if !item.doc.is_empty() {
            s.push_str(&format!("{}\n\n", item.doc));
        }
        s.push_str("| key | type | default | meaning |\n|---|---|---|---|\n");
        for m in &item.members {
            let inner = inner_type(&m.ty);
            if items.get(inner).is_some_and(|i| !i.is_enum) {
                continue;
            }
            let default = default_text(m, RAW_SOURCE).unwrap_or_else(|| "required".to_string());
            s.push_str(&format!(
                "| `{}` | {} | {} | {} |\n",
                m.name,
                toml_type(&m.ty, &items),
                default,
                m.doc.replace('|', "\\|")
            ));
        }
    }
    s
}

/// (TOML path, struct name) of every section and subsection, in declaration order.
fn collect_sections(
    items: &std::collections::BTreeMap<String, Item>,
    name: &str,
    prefix: &str,
    out: &mut Vec<(String, String)>,
) {
    let Some(item) = items.get(name) else { return };
    let mut subs = Vec::new();
    for m in &item.members {
        let inner = inner_type(&m.ty);
        if items.get(inner).is_some_and(|i| !i.is_enum) {
            let path = if prefix.is_empty() {
                m.name.clone()
            } else {
                format!("{prefix}.{}", m.name)
            };
            subs.push((path, inner.to_string()));
        }
    }
    let has_keys = item.members.iter().any(|m| {
        let inner = inner_type(&m.ty);
        items.get(inner).is_none_or(|i| i.is_enum)
    });
    if !prefix.is_empty() && has_keys {
        out.push((prefix.to_string(), name.to_string()));
    }
    for (path, inner) in subs {
        collect_sections(items, &inner, &path, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_struct_field_and_its_doc_are_read() {
        let items = parse(
            "/// Sec.\npub struct S {\n    /// The a.\n    #[serde(default)]\n    pub a: f64,\n    pub b: Option<u32>,\n}\n",
        );
        let s = &items["S"];
        assert_eq!(s.doc, "Sec.");
        assert_eq!(s.members[0].name, "a");
        assert_eq!(s.members[0].doc, "The a.");
        assert_eq!(default_text(&s.members[0], ""), Some("0".to_string()));
        assert_eq!(s.members[1].ty, "Option<u32>");
        assert_eq!(s.members[1].doc, "");
    }

    #[test]
    fn a_default_function_gives_its_value() {
        let src = "fn default_x() -> f64 {\n    12.0\n}\n";
        assert_eq!(default_fn_value(src, "default_x"), Some("12.0".to_string()));
    }

    #[test]
    fn the_profile_walk_reaches_nested_sections() {
        let f = fields();
        assert!(
            f.iter()
                .any(|f| f.path == "finger.bar.t1_stiffness_nm_per_rad")
        );
        assert!(f.iter().any(|f| f.path == "rig.cobotta.bcap_addr"));
        assert!(render().contains("## `[rig.sim]`"));
        assert!(render().contains("one of `\"either\"`, `\"before_move\"`"));
    }
}
