#include "tools/replay/internal/xml_scan.h"

#include <algorithm>
#include <cstring>

namespace wavefit::replay::internal {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool IsNameChar(char c) {
  return !IsSpace(c) && c != '=' && c != '>' && c != '/' && c != '<' && c != '"' && c != '\'';
}

int LineOf(const std::string& text, size_t at) {
  return 1 +
         static_cast<int>(std::count(text.begin(), text.begin() + std::min(at, text.size()), '\n'));
}

bool Fail(const std::string& text, size_t at, const std::string& what, std::string* error) {
  *error = "line " + std::to_string(LineOf(text, at)) + ": " + what;
  return false;
}

// Skips a markup construct that holds no element (comment, PI, CDATA, DOCTYPE) starting at
// `at`; returns npos when unterminated, `at` itself when there is none.
size_t SkipNonElement(const std::string& text, size_t at) {
  struct Markup {
    const char* open;
    const char* close;
  };
  static const Markup kMarkups[] = {
      {"<!--", "-->"}, {"<![CDATA[", "]]>"}, {"<?", "?>"}, {"<!", ">"}};
  for (const Markup& markup : kMarkups) {
    if (text.compare(at, std::strlen(markup.open), markup.open) != 0) continue;
    const size_t close = text.find(markup.close, at + std::strlen(markup.open));
    return close == std::string::npos ? close : close + std::strlen(markup.close);
  }
  return at;
}

// Parses the attributes of a start tag from `at` (just after the name) up to '>' or '/>'.
// Returns the position after '>', or npos on a malformed tag; sets `empty` for '/>'.
size_t ParseAttributes(const std::string& text, size_t at, XmlElement* element, bool* empty) {
  while (at < text.size()) {
    const size_t attribute_begin = at;
    while (at < text.size() && IsSpace(text[at])) ++at;
    if (at >= text.size()) return std::string::npos;
    if (text[at] == '>') return at + 1;
    if (text.compare(at, 2, "/>") == 0) {
      *empty = true;
      return at + 2;
    }
    XmlAttribute attribute;
    attribute.begin = attribute_begin;
    const size_t name_begin = at;
    while (at < text.size() && IsNameChar(text[at])) ++at;
    attribute.name = text.substr(name_begin, at - name_begin);
    while (at < text.size() && IsSpace(text[at])) ++at;
    if (attribute.name.empty() || at >= text.size() || text[at] != '=') return std::string::npos;
    ++at;
    while (at < text.size() && IsSpace(text[at])) ++at;
    if (at >= text.size() || (text[at] != '"' && text[at] != '\'')) return std::string::npos;
    const size_t close = text.find(text[at], at + 1);
    if (close == std::string::npos) return close;
    attribute.value = text.substr(at + 1, close - at - 1);
    attribute.end = at = close + 1;
    element->attributes.push_back(attribute);
  }
  return std::string::npos;
}

}  // namespace

const XmlAttribute* XmlElement::Find(const std::string& attribute) const {
  for (const XmlAttribute& a : attributes) {
    if (a.name == attribute) return &a;
  }
  return nullptr;
}

bool ScanXml(const std::string& text, std::vector<XmlElement>* elements, std::string* error) {
  elements->clear();
  std::vector<int> open;
  size_t at = 0;
  while ((at = text.find('<', at)) != std::string::npos) {
    const size_t skipped = SkipNonElement(text, at);
    if (skipped == std::string::npos)
      return Fail(text, at, "unterminated comment or markup", error);
    if (skipped != at) {
      at = skipped;
      continue;
    }
    if (text.compare(at, 2, "</") == 0) {
      const size_t close = text.find('>', at);
      if (close == std::string::npos) return Fail(text, at, "unterminated end tag", error);
      size_t name_end = at + 2;
      while (name_end < close && IsNameChar(text[name_end])) ++name_end;
      const std::string name = text.substr(at + 2, name_end - at - 2);
      if (open.empty() || (*elements)[open.back()].name != name) {
        return Fail(text, at, "end tag </" + name + "> does not match", error);
      }
      (*elements)[open.back()].end = close + 1;
      open.pop_back();
      at = close + 1;
      continue;
    }
    XmlElement element;
    element.begin = at;
    element.parent = open.empty() ? -1 : open.back();
    size_t name_end = at + 1;
    while (name_end < text.size() && IsNameChar(text[name_end])) ++name_end;
    element.name = text.substr(at + 1, name_end - at - 1);
    if (element.name.empty()) return Fail(text, at, "malformed tag", error);
    bool empty = false;
    element.tag_end = ParseAttributes(text, name_end, &element, &empty);
    if (element.tag_end == std::string::npos)
      return Fail(text, at, "malformed <" + element.name + "> tag", error);
    element.end = element.tag_end;
    elements->push_back(element);
    if (!empty) open.push_back(static_cast<int>(elements->size()) - 1);
    at = element.tag_end;
  }
  if (!open.empty())
    return Fail(text,
                (*elements)[open.back()].begin,
                "<" + (*elements)[open.back()].name + "> is not closed",
                error);
  return true;
}

std::string ApplyXmlEdits(const std::string& text, std::vector<XmlEdit> edits) {
  // Outer edits first among those starting together, so that nested ones are recognised.
  std::sort(edits.begin(), edits.end(), [](const XmlEdit& a, const XmlEdit& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end > b.end;
  });
  std::string out;
  size_t at = 0;
  for (const XmlEdit& edit : edits) {
    if (edit.begin < at) continue;  // inside an edit already applied
    out.append(text, at, edit.begin - at);
    out += edit.text;
    out.append(
        static_cast<size_t>(std::count(text.begin() + edit.begin, text.begin() + edit.end, '\n')),
        '\n');
    at = edit.end;
  }
  out.append(text, at, std::string::npos);
  return out;
}

}  // namespace wavefit::replay::internal
