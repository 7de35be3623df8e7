//! The page `neurogen share` publishes, made from text that may be hostile (a study's title, an
//! experiment's name, a report's Markdown): every value is escaped for where it goes, the
//! Markdown is rendered with its raw HTML shown as text and only safe links kept, and the template
//! is filled in one pass, so that text in a value is never read as a placeholder. The page's
//! Content-Security-Policy ([`CONTENT_SECURITY_POLICY`]) lets it load only its own files.

use pulldown_cmark::{CowStr, Event, Options, Parser, Tag};

/// What the page allows: its own script, style, figures and the viewer's frame, nothing else
/// (no inline script, no other origin, no plugin, no form).
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'none'; script-src 'self'; style-src 'self'; \
     img-src 'self'; frame-src 'self'; connect-src 'self'; base-uri 'none'; form-action 'none'";

/// A recording on the page: its button's name and its path in the folder.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Shown {
    /// The button's text.
    pub name: String,
    /// Its path in the folder, relative.
    pub path: String,
}

/// What fills the template.
#[derive(Debug, Clone, Default)]
pub struct PageText {
    /// The page's title (its `<title>` and heading).
    pub title: String,
    /// One sentence under the title.
    pub about: String,
    /// What the page was made from (a folder's name).
    pub source: String,
    /// The viewer's version.
    pub rerun_version: String,
    /// The body, as Markdown.
    pub markdown: String,
    /// The recordings' buttons.
    pub recordings: Vec<Shown>,
}

/// The page: `template` with each `{{name}}` replaced once by its value, escaped for HTML (the
/// body rendered from Markdown, the recordings as JSON that no `<` can end). An unknown
/// placeholder is left as it is.
pub fn render(template: &str, text: &PageText) -> String {
    let mut out = String::with_capacity(template.len() + text.markdown.len() * 2);
    let mut rest = template;
    while let Some(open) = rest.find("{{") {
        let Some(close) = rest[open..].find("}}").map(|c| open + c) else { break };
        out.push_str(&rest[..open]);
        let name = &rest[open + 2..close];
        match value(name, text) {
            Some(v) => out.push_str(&v),
            None => out.push_str(&rest[open..close + 2]),
        }
        rest = &rest[close + 2..];
    }
    out.push_str(rest);
    out
}

fn value(name: &str, text: &PageText) -> Option<String> {
    Some(match name {
        "title" => escape(&text.title),
        "about" => escape(&text.about),
        "source" => escape(&text.source),
        "rerun_version" => escape(&text.rerun_version),
        "csp" => escape(CONTENT_SECURITY_POLICY),
        "body" => markdown_html(&text.markdown),
        "recordings" => script_json(&text.recordings),
        _ => return None,
    })
}

/// Text for HTML: in an element or in a quoted attribute.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// Markdown as HTML, tables on; raw HTML in it is shown as text, and a link or image whose
/// target is not a relative path, an anchor or an http(s) or mailto URL points nowhere.
pub fn markdown_html(markdown: &str) -> String {
    let events = Parser::new_ext(markdown, Options::ENABLE_TABLES).map(|event| match event {
        Event::Html(html) | Event::InlineHtml(html) => Event::Text(html),
        Event::Start(Tag::Link { link_type, dest_url, title, id }) => {
            Event::Start(Tag::Link { link_type, dest_url: safe_url(dest_url), title, id })
        }
        Event::Start(Tag::Image { link_type, dest_url, title, id }) => {
            Event::Start(Tag::Image { link_type, dest_url: safe_url(dest_url), title, id })
        }
        other => other,
    });
    let mut html = String::new();
    pulldown_cmark::html::push_html(&mut html, events);
    html
}

/// A link's target, or `#` for one that could run code or leave the site unasked
/// (`javascript:`, `data:`, `file:`, ...).
fn safe_url(url: CowStr<'_>) -> CowStr<'_> {
    // Browsers drop whitespace and control characters in a scheme (`java\tscript:`).
    let plain: String = url.chars().filter(|c| !c.is_ascii_control() && !c.is_whitespace()).collect();
    let scheme = plain.split_once(':').map(|(s, _)| s.to_ascii_lowercase());
    let relative = scheme.as_deref().is_none_or(|s| s.contains(['/', '?', '#']));
    if relative || matches!(scheme.as_deref(), Some("http" | "https" | "mailto")) {
        url
    } else {
        CowStr::Borrowed("#")
    }
}

/// The recordings as JSON for a `<script type="application/json">`: `<`, `>` and `&` written as
/// `\u` escapes, so that no text in a name can close the element or open a comment.
fn script_json(recordings: &[Shown]) -> String {
    let json = serde_json::to_string(recordings).unwrap_or_else(|_| "[]".into());
    json.replace('<', "\\u003c").replace('>', "\\u003e").replace('&', "\\u0026")
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEMPLATE: &str = "<title>{{title}}</title><h1>{{title}}</h1><p>{{about}}</p>\
        <main>{{body}}</main><script type=\"application/json\">{{recordings}}</script>{{unknown}}";

    #[test]
    fn hostile_text_stays_text() {
        let text = PageText {
            title: "<script>alert(1)</script> {{body}}".into(),
            about: "\" onmouseover=\"x".into(),
            markdown: "<img src=x onerror=alert(1)>\n\n[a](javascript:alert(1)) [b](figures/b.png) \
                       [c](https://x.org) <b>bold</b> {{recordings}}"
                .into(),
            recordings: vec![Shown {
                name: "</script><script>alert(2)</script>".into(),
                path: "r/x.rrd".into(),
            }],
            ..PageText::default()
        };
        let page = render(TEMPLATE, &text);
        assert!(!page.contains("<script>alert"), "{page}");
        assert!(!page.contains("<img"), "{page}");
        assert!(!page.contains("<b>"), "{page}");
        assert!(!page.contains("javascript:"), "{page}");
        assert!(
            page.contains("&lt;script&gt;alert(1)&lt;/script&gt; {{body}}"),
            "a title is not expanded: {page}"
        );
        assert!(page.contains("href=\"figures/b.png\"") && page.contains("href=\"https://x.org\""));
        assert!(page.contains("&lt;img src=x onerror=alert(1)&gt;"), "{page}");
        assert!(page.contains("{{recordings}}</p>") || page.contains("{{recordings}}"), "body text kept");
        assert_eq!(page.matches("<script").count(), 1, "{page}");
        assert!(page.ends_with("</script>{{unknown}}"));
    }

    #[test]
    fn relative_links_keep_their_targets() {
        for url in ["recordings/a.rrd", "./x.png", "#top", "a/b:c", "https://x.org/y", "mailto:a@b"] {
            assert_eq!(safe_url(CowStr::Borrowed(url)).as_ref(), url);
        }
        for url in [
            "javascript:alert(1)",
            "JavaScript:x",
            "data:text/html,x",
            "file:///etc/passwd",
            "vbscript:x",
            " java\tscript:x",
        ] {
            assert_eq!(safe_url(CowStr::Borrowed(url)).as_ref(), "#", "{url}");
        }
    }
}
