#pragma once

// A small XML scanner for rewriting MJCF text in place: it finds the elements and attributes
// with their byte spans, so that edits (dropping an attribute or an element, inserting one)
// leave every other byte, and so every line number in MuJoCo's own error messages, unchanged.
// It knows comments, processing instructions, CDATA, DOCTYPE and both attribute quotes; it does
// not validate (MuJoCo's parser does that afterwards).

#include <string>
#include <vector>

namespace wavefit::replay::internal {

struct XmlAttribute {
  std::string name;
  std::string
      value;         ///< As written (entities not expanded: MJCF attribute values rarely use them).
  size_t begin = 0;  ///< Span of ` name="value"`, leading whitespace included.
  size_t end = 0;
};

struct XmlElement {
  std::string name;
  size_t begin = 0;    ///< '<' of the start tag.
  size_t tag_end = 0;  ///< One past the start tag's '>'.
  size_t end = 0;      ///< One past the element's end ('>' of the end tag, or tag_end if empty).
  int parent = -1;     ///< Index of the enclosing element, -1 at the top.
  std::vector<XmlAttribute> attributes;

  /// The attribute's value, or nullptr.
  const XmlAttribute* Find(const std::string& attribute) const;
};

/// The elements of `text` in document order. @returns false with `error` ("line 12: ...") when
/// a tag is not closed or end tags do not match.
bool ScanXml(const std::string& text, std::vector<XmlElement>* elements, std::string* error);

/// One change to the text: replace [begin, end) by `text`.
struct XmlEdit {
  size_t begin = 0;
  size_t end = 0;
  std::string text;
};

/// Applies the edits; an edit inside another one's span is dropped (its element went with the
/// outer one). Removed text is replaced by the newlines it held, so line numbers stay.
std::string ApplyXmlEdits(const std::string& text, std::vector<XmlEdit> edits);

}  // namespace wavefit::replay::internal
