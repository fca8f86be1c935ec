"""Render a JSON-shaped scene tree as the XML of scene-format.md (for JSON/XML equivalence)."""
from __future__ import annotations

from xml.sax.saxutils import quoteattr

CURVES = ("percent", "weight", "bank_amount", "smoothness")


def _val(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return " ".join(repr(float(x)) for x in _flat(v))
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _flat(v):
    for x in v:
        if isinstance(x, list):
            yield from _flat(x)
        else:
            yield x


def _attrs(d, skip=()):
    return "".join(f" {k}={quoteattr(_val(v))}" for k, v in d.items()
                   if k not in skip and not isinstance(v, dict))


def _curve(tag, c, out, ind):
    if not isinstance(c, dict):
        return
    if c["type"] == "sampled":
        out.append(f'{ind}<{tag}{_attrs(c, ("values",))}>{_val(c["values"])}</{tag}>')
        return
    out.append(f"{ind}<{tag}{_attrs(c, ('keys',))}>")
    for k in c["keys"]:
        out.append(f"{ind}  <key{_attrs(k)}/>")
    out.append(f"{ind}</{tag}>")


def _transform(tr, out, ind, tag="transform"):
    if isinstance(tr, dict):
        out.append(f"{ind}<{tag}{_attrs(tr, ('matrices',))}>")
        for m in tr["matrices"]:
            out.append(f"{ind}  <matrix>{_val(m)}</matrix>")
        out.append(f"{ind}</{tag}>")
    elif tr is not None:
        out.append(f"{ind}<{tag}>{_val(tr)}</{tag}>")


def _camera(cam, out, ind):
    if cam is None:
        return
    fov = cam.get("fov")
    if isinstance(fov, dict):
        out.append(f"{ind}<camera{_attrs(cam)}>")
        _curve("fov", fov, out, ind + "  ")
        out.append(f"{ind}</camera>")
    else:
        out.append(f"{ind}<camera{_attrs(cam)}/>")


def _sampled_track(tag, v, out, ind):
    if not isinstance(v, dict):
        return
    key, item = ("quaternions", "q") if tag in ("local_rotation", "rotation") else ("vectors", "v")
    out.append(f"{ind}<{tag}{_attrs(v, (key,))}>")
    for x in v[key]:
        out.append(f"{ind}  <{item}>{_val(x)}</{item}>")
    out.append(f"{ind}</{tag}>")


def _path_constraint(pc, out, ind):
    skip = ("paths",) + tuple(c for c in CURVES if isinstance(pc.get(c), dict))
    out.append(f"{ind}<path_constraint{_attrs(pc, skip)}>")
    for p in pc["paths"]:
        w = p.get("weight")
        if isinstance(w, dict):
            out.append(f"{ind}  <path{_attrs(p, ('weight',))}>")
            _curve("weight", w, out, ind + "    ")
            out.append(f"{ind}  </path>")
        else:
            out.append(f"{ind}  <path{_attrs(p)}/>")
    for c in CURVES:
        _curve(c, pc.get(c), out, ind + "  ")
    out.append(f"{ind}</path_constraint>")


def _position(tag, v, out, ind):
    """A vector source: text, sampled <v> children, or xyz curves (attributes when constant)."""
    if isinstance(v, list):
        out.append(f"{ind}<{tag}>{_val(v)}</{tag}>")
    elif v.get("type") == "sampled":
        out.append(f"{ind}<{tag}{_attrs(v, ('vectors',))}>")
        for x in v["vectors"]:
            out.append(f"{ind}  <v>{_val(x)}</v>")
        out.append(f"{ind}</{tag}>")
    else:
        consts = {k: c for k, c in v.items() if k in "xyz" and not isinstance(c, dict)}
        out.append(f"{ind}<{tag} type=\"xyz\"{_attrs(consts)}>")
        for k in "xyz":
            _curve(k, v.get(k), out, ind + "  ")
        out.append(f"{ind}</{tag}>")


def _look_at(la, out, ind):
    out.append(f"{ind}<look_at{_attrs(la, ('targets',))}>")
    for t in la["targets"]:
        w = t.get("weight")
        if isinstance(w, dict):
            out.append(f"{ind}  <target{_attrs(t, ('weight',))}>")
            _curve("weight", w, out, ind + "    ")
            out.append(f"{ind}  </target>")
        else:
            out.append(f"{ind}  <target{_attrs(t)}/>")
    out.append(f"{ind}</look_at>")


def _inherit(v, out, ind):
    if v is not None:
        flags = "".join(f" {k}=" + quoteattr(" ".join("true" if b else "false" for b in x))
                        for k, x in v.items())
        out.append(f"{ind}<inherit{flags}/>")


def _list(tag, lst, out, ind):
    out.append(f"{ind}<{tag}{_attrs(lst, ('layers',))}>")
    for layer in lst["layers"]:
        w = layer.get("weight")
        skip = ("position", "rotation") + (("weight",) if isinstance(w, dict) else ())
        out.append(f"{ind}  <layer{_attrs(layer, skip)}>")
        _curve("weight", w, out, ind + "    ")
        if "path_constraint" in layer:
            _path_constraint(layer["path_constraint"], out, ind + "    ")
        if "position" in layer:
            _position("position", layer["position"], out, ind + "    ")
        if "rotation" in layer:
            r = layer["rotation"]
            if isinstance(r, dict):
                _sampled_track("rotation", r, out, ind + "    ")
            else:
                out.append(f"{ind}    <rotation>{_val(r)}</rotation>")
        if "look_at" in layer:
            _look_at(layer["look_at"], out, ind + "    ")
        out.append(f"{ind}  </layer>")
    out.append(f"{ind}</{tag}>")


def _reference(ref, out, ind):
    if ref:
        out.append(f"{ind}<reference>")
        camera = [k for k in ("fov", "aspect", "near", "far") if k in ref]  # version 4
        for i, (t, m) in enumerate(zip(ref["times"], ref["transforms"], strict=False)):
            extra = "".join(f' {k}="{_val(ref[k][i])}"' for k in camera)
            out.append(f'{ind}  <transform time="{_val(t)}"{extra}>{_val(m)}</transform>')
        out.append(f"{ind}</reference>")


def _anchors(anchors, out, ind):
    for a in anchors or ():
        out.append(f'{ind}<anchor time="{_val(a["time"])}">{_val(a["transform"])}</anchor>')


def render(tree) -> str:
    out = [f'<maxpath version="{tree["maxpath"]}">']
    for tag in ("source", "units", "time"):
        if tag in tree:  # XML's source holds attributes only: the exporter's lists stay in JSON
            fields = {k: v for k, v in tree[tag].items() if not (tag == "source" and isinstance(v, list))}
            out.append(f"  <{tag}{_attrs(fields)}/>")
    for s in tree["shapes"]:
        out.append(f"  <shape{_attrs(s, ('splines', 'transform'))}>")
        tr = s.get("transform")
        if isinstance(tr, dict):
            out.append(f"    <transform{_attrs(tr, ('matrices',))}>")
            for m in tr["matrices"]:
                out.append(f"      <matrix>{_val(m)}</matrix>")
            out.append("    </transform>")
        elif tr is not None:
            out.append(f"    <transform>{_val(tr)}</transform>")
        for sp in s["splines"]:
            out.append(f"    <spline{_attrs(sp, ('knots',))}>")
            for k in sp["knots"]:
                out.append(f"      <knot{_attrs(k)}/>")
            out.append("    </spline>")
        out.append("  </shape>")
    for n in tree.get("nodes", []):
        attrs = _attrs(n, ("transform", "camera", "local_transform", "inherit", "look_at_controller",
                           "reference"))
        out.append(f"  <node{attrs}>")
        _transform(n.get("transform"), out, "    ")
        _transform(n.get("local_transform"), out, "    ", "local_transform")
        _camera(n.get("camera"), out, "    ")
        _inherit(n.get("inherit"), out, "    ")
        lac = n.get("look_at_controller")
        if lac is not None:
            roll = lac.get("roll")
            skip = ("position", "scale") + (("roll",) if isinstance(roll, dict) else ())
            out.append(f"    <look_at_controller{_attrs(lac, skip)}>")
            if "position" in lac:
                _position("position", lac["position"], out, "      ")
            sc = lac.get("scale")
            if isinstance(sc, dict):
                _sampled_track("scale", sc, out, "      ")
            elif sc is not None:
                out.append(f"      <scale>{_val(sc)}</scale>")
            _curve("roll", roll, out, "      ")
            out.append("    </look_at_controller>")
        _reference(n.get("reference"), out, "    ")
        out.append("  </node>")
    for o in tree["objects"]:
        skip = ('path_constraint', 'reference', 'camera', 'position_list', 'rotation_list', 'look_at',
                'position', 'inherit', 'anchors')
        out.append(f"  <object{_attrs(o, skip)}>")
        _camera(o.get("camera"), out, "    ")
        for tag in ("local_rotation", "local_scale"):
            _sampled_track(tag, o.get(tag), out, "    ")
        if "path_constraint" in o:
            _path_constraint(o["path_constraint"], out, "    ")
        if "position" in o:
            _position("position", o["position"], out, "    ")
        for tag in ("position_list", "rotation_list"):
            if tag in o:
                _list(tag, o[tag], out, "    ")
        if "look_at" in o:
            _look_at(o["look_at"], out, "    ")
        _inherit(o.get("inherit"), out, "    ")
        _reference(o.get("reference"), out, "    ")
        _anchors(o.get("anchors"), out, "    ")
        out.append("  </object>")
    out.append("</maxpath>")
    return "\n".join(out) + "\n"
