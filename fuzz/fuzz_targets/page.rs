//! The shared page made from arbitrary titles, names and Markdown: whatever the text, the page
//! holds the template's own elements and no more (no `<script>`, `<iframe>`, `<meta>` of the
//! text's), only the tags Markdown makes besides, no event-handler attribute and no `javascript:`
//! link.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurogen::page::{PageText, Shown, render};

const TEMPLATE: &str = include_str!("../../assets/web/page.html");
/// What the Markdown renderer may add to the template's elements.
const MARKDOWN_TAGS: [&str; 25] = [
    "p", "a", "img", "table", "thead", "tbody", "tr", "th", "td", "h1", "h2", "h3", "h4", "h5", "h6",
    "em", "strong", "code", "pre", "ul", "ol", "li", "blockquote", "hr", "br",
];
const ATTRIBUTES: [&str; 9] = ["href", "src", "alt", "title", "style", "start", "class", "type", "id"];

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let mut fields = text.split('\u{1}');
    let mut next = || fields.next().unwrap_or_default().to_string();
    let page = PageText {
        title: next(),
        about: next(),
        source: next(),
        rerun_version: next(),
        markdown: next(),
        recordings: vec![Shown { name: next(), path: next() }],
    };
    let made = render(TEMPLATE, &page);
    let blank = render(TEMPLATE, &PageText::default());
    let (tags, blank_tags) = (tags_of(&made), tags_of(&blank));
    for (name, attributes) in &tags {
        let template_count = blank_tags.iter().filter(|(n, _)| n == name).count();
        let count = tags.iter().filter(|(n, _)| n == name).count();
        assert!(
            count == template_count || MARKDOWN_TAGS.contains(&name.as_str()),
            "a <{name}> that is not the template's: {made}"
        );
        if !blank_tags.contains(&(name.clone(), attributes.clone())) {
            for a in attributes {
                assert!(ATTRIBUTES.contains(&a.0.as_str()), "<{name} {}=...> from the text: {made}", a.0);
                assert!(!a.1.to_ascii_lowercase().trim_start().starts_with("javascript:"), "{made}");
            }
        }
    }
});

/// Every opening tag's name and attributes, in order (lowercase names; the page's text is escaped,
/// so every `<` the scan meets opens a tag).
fn tags_of(html: &str) -> Vec<(String, Vec<(String, String)>)> {
    let mut tags = Vec::new();
    let bytes = html.as_bytes();
    let mut i = 0;
    while let Some(at) = html[i..].find('<').map(|p| p + i) {
        i = at + 1;
        let name: String =
            html[i..].chars().take_while(|c| c.is_ascii_alphanumeric()).collect::<String>().to_ascii_lowercase();
        if name.is_empty() {
            continue;
        }
        i += name.len();
        let mut attributes = Vec::new();
        loop {
            while i < bytes.len() && bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            if i >= bytes.len() || bytes[i] == b'>' || bytes[i] == b'/' {
                break;
            }
            let key: String = html[i..]
                .chars()
                .take_while(|c| !c.is_ascii_whitespace() && *c != '=' && *c != '>')
                .collect::<String>()
                .to_ascii_lowercase();
            i += key.len().max(1);
            let mut value = String::new();
            if bytes.get(i) == Some(&b'=') && bytes.get(i + 1) == Some(&b'"') {
                let end = html[i + 2..].find('"').map_or(bytes.len(), |e| e + i + 2);
                value = html[i + 2..end].to_string();
                i = end + 1;
            }
            attributes.push((key, value));
        }
        tags.push((name, attributes));
    }
    tags
}
