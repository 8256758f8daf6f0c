//! What the examples that write the docs share.

/// `doc` with the block between `<!-- generated:NAME -->` and `<!-- /generated:NAME -->`
/// replaced by `body` (appended at the end if the markers are missing).
pub fn replace_block(doc: &str, name: &str, body: &str) -> String {
    let open = format!("<!-- generated:{name} -->");
    let close = format!("<!-- /generated:{name} -->");
    match (doc.find(&open), doc.find(&close)) {
        (Some(a), Some(b)) if a < b => format!("{}{open}\n{body}{}", &doc[..a], &doc[b..]),
        _ => format!("{doc}\n{open}\n{body}{close}\n"),
    }
}
