"""A strict reading of an FMI modelDescription.xml against the standard's own XSDs (the ones fmpy
ships): every element and every attribute of the document must be one that the schema declares
for that place. Unlike `xmllint --schema`, the wildcards are errors: FMI 3.0 gives most elements
`<xs:anyAttribute processContents="lax"/>`, so a validating parser accepts any misspelt
attribute there (FMI 2.0's `providesDirectionalDerivative` on an FMI 3.0 `<ModelExchange>`
passed `xmllint` and fmpy, while a strict importer refused the FMU), and `<xs:any>` would let
any element through.

What is read from the XSDs: global `element`, `complexType`, `simpleType`, `group` and
`attributeGroup` definitions of the main schema file and of every file it includes;
per complex type its `attribute`s (by name or ref), `attributeGroup` refs, the content model's
`element`s (inline, by type or by ref) through `sequence`/`choice`/`all`/`group`, and
`complexContent`/`simpleContent` `extension`/`restriction` of a base type. Only the names are
checked (the types, occurrence counts and order are what `xmllint --schema` checks)."""

import pathlib
import xml.etree.ElementTree as ET

XS = "{http://www.w3.org/2001/XMLSchema}"
XSI = "{http://www.w3.org/2001/XMLSchema-instance}"
XML_NS = "{http://www.w3.org/XML/1998/namespace}"


def _local(qname: str) -> str:
    """`xs:string` -> `string`, `fmi3ScalarVariable` -> itself."""
    return qname.split(":", 1)[-1]


class Schema:
    """The global definitions of a schema file and of the files it includes."""

    def __init__(self, main: pathlib.Path):
        self.elements, self.types, self.groups, self.attribute_groups, self.attributes = {}, {}, {}, {}, {}
        self.files = []
        todo = [main]
        while todo:
            f = todo.pop()
            if f in self.files:
                continue
            self.files.append(f)
            root = ET.parse(f).getroot()
            todo += [f.parent / i.get("schemaLocation") for i in root.iter(XS + "include")]
            for node in root:
                name = node.get("name")
                table = {
                    XS + "element": self.elements,
                    XS + "complexType": self.types,
                    XS + "simpleType": self.types,
                    XS + "group": self.groups,
                    XS + "attributeGroup": self.attribute_groups,
                    XS + "attribute": self.attributes,
                }.get(node.tag)
                if table is not None and name:
                    assert name not in table, f"{name} defined twice ({f})"
                    table[name] = node
        self._cache = {}

    def _type_of(self, decl):
        """The complexType/simpleType node an element declaration uses (None: xs: built-in)."""
        if decl.get("ref"):
            decl = self.elements[_local(decl.get("ref"))]
        for child in decl:
            if child.tag in (XS + "complexType", XS + "simpleType"):
                return child
        t = decl.get("type")
        if t is None or t.startswith("xs:"):
            return None
        return self.types[_local(t)]

    def allowed(self, decl):
        """(attribute names, {child element name: declaration}, wildcards seen) of an element
        declaration."""
        key = id(decl)
        if key not in self._cache:
            attrs, children, wild = set(), {}, []
            t = self._type_of(decl)
            if t is not None:
                self._collect(t, attrs, children, wild)
            self._cache[key] = (attrs, children, wild)
        return self._cache[key]

    def _collect(self, node, attrs, children, wild):
        tag = node.tag
        if tag == XS + "attribute":
            attrs.add(_local(node.get("name") or node.get("ref")))
        elif tag == XS + "attributeGroup" and node.get("ref"):
            self._collect(self.attribute_groups[_local(node.get("ref"))], attrs, children, wild)
        elif tag == XS + "group" and node.get("ref"):
            self._collect(self.groups[_local(node.get("ref"))], attrs, children, wild)
        elif tag == XS + "element":
            name = _local(node.get("name") or node.get("ref"))
            children[name] = node
        elif tag == XS + "anyAttribute":
            wild.append("anyAttribute")
        elif tag == XS + "any":
            wild.append("any")
        elif tag in (XS + "extension", XS + "restriction") and node.get("base"):
            base = node.get("base")
            if not base.startswith("xs:") and _local(base) in self.types:
                # An extension adds to the base's content; a restriction of a complex type
                # restates what it keeps, so only its own children count.
                if tag == XS + "extension":
                    self._collect(self.types[_local(base)], attrs, children, wild)
            for child in node:
                self._collect(child, attrs, children, wild)
        elif tag in (XS + "annotation", XS + "simpleType"):
            pass  # documentation, or a simple type's facets: no attributes, no elements
        else:
            # complexType, sequence, choice, all, complexContent, simpleContent, attributeGroup
            # and group definitions: their declarations are their children.
            for child in node:
                self._collect(child, attrs, children, wild)


def violations(schema: Schema, document: str) -> list:
    """Every element and attribute of `document` that `schema` does not declare where it stands,
    as `path: what` lines (empty: the document uses only declared names)."""
    root = ET.fromstring(document)
    if root.tag not in schema.elements:
        return [f"/{root.tag}: not a global element of the schema"]
    out = []

    def walk(element, decl, path):
        attrs, children, _wild = schema.allowed(decl)
        for a in element.attrib:
            if a.startswith(XSI):
                continue  # xsi:noNamespaceSchemaLocation and the like: about the schema itself
            if (a[len(XML_NS):] if a.startswith(XML_NS) else a) not in attrs:
                out.append(f"{path}: attribute {a!r} is not declared (declared: {sorted(attrs)})")
        for child in element:
            if not isinstance(child.tag, str):
                continue  # a comment or processing instruction
            where = f"{path}/{child.tag}"
            if child.tag not in children:
                out.append(f"{where}: element not declared in {element.tag} (declared: {sorted(children)})")
                continue
            walk(child, children[child.tag], where)

    walk(root, schema.elements[root.tag], f"/{root.tag}")
    return out
