"""A JSON Schema of tree files, generated from the registry (``pico-bt schema trees``).

Editors that speak the YAML language server (VS Code's YAML extension, Neovim, JetBrains)
read it from the first line of a tree file, ``# yaml-language-server: $schema=...``, and then
complete type names and parameters and underline mistakes as you type. The schema says what
the loader says (``pico_bt.trees.loader``), as far as JSON Schema can: the file header
(``description`` required and not blank, ``mission``, ``map``, ``time_limit_s``, ``tick_hz``, ``inputs``,
the safety decorator's ``safety:``), the node forms (``{type: ...}`` with the type's own
parameters, ``{include: FILE}``), children for composites and one child for decorators, and
every registered type's parameters with their descriptions, units (in the descriptions),
ranges and defaults, taken from the type's pydantic ``Params`` model. What it cannot say
(an include that exists, no include cycle, the node's path in errors) the loader still does.
"""

from __future__ import annotations

from collections.abc import Collection
from typing import Any

from pydantic import BaseModel
from pydantic.json_schema import models_json_schema

from pico_bt.core.limits import MAX_TICK_HZ, MAX_TIME_LIMIT_S, MIN_TICK_HZ
from pico_bt.trees.registry import NodeType, Registry

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
TREE_SCHEMA_ID = "https://pico-bt.invalid/schemas/tree.schema.json"  # a name, not fetched
NOT_BLANK = r"\S"  # a string with something other than white space in it
NODE_NAME = {
    "type": "string",
    "pattern": NOT_BLANK,
    "description": "the node's name (default: its type)",
}


def _params_schemas(types: list[NodeType]) -> tuple[dict[str, dict[str, Any]], dict[str, Any]]:
    """Each type's parameter schema (by type name) and the shared ``$defs`` they refer to."""
    models: list[type[BaseModel]] = sorted({t.params for t in types}, key=lambda m: m.__qualname__)
    keyed, top = models_json_schema(
        [(m, "validation") for m in models], ref_template="#/$defs/{model}"
    )
    defs: dict[str, Any] = dict(top.get("$defs", {}))
    by_type: dict[str, dict[str, Any]] = {}
    for t in types:
        ref = keyed[(t.params, "validation")]["$ref"].split("/")[-1]
        by_type[t.name] = defs[ref]
    # the parameter models are inlined into each node; keep only what they refer to
    used = {ref for s in by_type.values() for ref in _refs(s)}
    return by_type, {k: v for k, v in defs.items() if k in used}


def _refs(schema: Any) -> set[str]:
    found: set[str] = set()
    if isinstance(schema, dict):
        ref = schema.get("$ref")
        if isinstance(ref, str):
            found.add(ref.split("/")[-1])
        for v in schema.values():
            found |= _refs(v)
    elif isinstance(schema, list):
        for v in schema:
            found |= _refs(v)
    return found


def _node_schema(t: NodeType, params: dict[str, Any]) -> dict[str, Any]:
    props: dict[str, Any] = {
        "type": {"const": t.name, "description": t.doc or f"a {t.kind}"},
        "name": NODE_NAME,
    }
    required = ["type"]
    if t.kind == "composite":
        props["children"] = {
            "type": "array",
            "minItems": 1,
            "items": {"$ref": "#/$defs/node"},
            "description": "the children, ticked in order",
        }
        required.append("children")
    elif t.kind == "decorator":
        props["child"] = {"$ref": "#/$defs/node", "description": "the one decorated child"}
        required.append("child")
    props.update(params.get("properties", {}))
    required += [r for r in params.get("required", []) if r not in required]
    return {
        "type": "object",
        "title": t.name,
        "description": f"{t.kind}: {t.doc}" if t.doc else t.kind,
        "properties": props,
        "required": required,
        "additionalProperties": False,
    }


def tree_schema(registry: Registry, missions: Collection[str] = ()) -> dict[str, Any]:
    """The JSON Schema of a tree file for ``registry`` and the installed ``missions``."""
    safety = registry.safety_type
    types = [t for t in registry if safety is None or t.name != safety.name]
    types.sort(key=lambda t: t.name)
    params, defs = _params_schemas(types + ([safety] if safety is not None else []))
    nodes = {f"type.{t.name}": _node_schema(t, params[t.name]) for t in types}
    include = {
        "type": "object",
        "title": "include",
        "description": "a whole tree file as one node, relative to this file",
        "properties": {
            "include": {"type": "string", "pattern": NOT_BLANK, "description": "a tree file"},
            "name": {"type": "string", "pattern": NOT_BLANK, "description": "renames its root"},
        },
        "required": ["include"],
        "additionalProperties": False,
    }
    node = {
        "description": "a node: {type: NAME, ...its parameters} or {include: FILE}",
        "type": "object",
        "oneOf": [{"required": ["include"]}, {"required": ["type"]}],
        "properties": {
            "type": {"enum": [t.name for t in types], "description": "a registered node type"}
        },
        "allOf": [
            {"if": {"required": ["include"]}, "then": {"$ref": "#/$defs/include"}},
            *(
                {
                    "if": {"properties": {"type": {"const": t.name}}, "required": ["type"]},
                    "then": {"$ref": f"#/$defs/type.{t.name}"},
                }
                for t in types
            ),
        ],
    }
    header: dict[str, Any] = {
        "description": {
            "type": "string",
            "pattern": NOT_BLANK,
            "description": "required: one sentence of intent",
        },
        "mission": {
            "enum": sorted(missions),
            "description": "the mission this tree runs (an installed mission)",
        }
        if missions
        else {"type": "string", "description": "the mission this tree runs"},
        "map": {
            "type": "string",
            "pattern": NOT_BLANK,
            "description": "default map file, relative to this file",
        },
        "time_limit_s": {
            "type": "number",
            "exclusiveMinimum": 0,
            "maximum": MAX_TIME_LIMIT_S,
            "description": "mission time limit, s (default: the mission's); the mission guard "
            "uses it too: write it once, here",
        },
        "tick_hz": {
            "type": "number",
            "minimum": MIN_TICK_HZ,
            "maximum": MAX_TICK_HZ,
            "description": "tick rate, Hz (default 10)",
        },
        "inputs": {
            "type": "array",
            "items": {"type": "string", "pattern": "^[a-z][a-z0-9_]*$"},
            "description": "the mission inputs this tree needs, by run option (world_model: "
            "--world-model FILE); a run without one is refused",
        },
        "root": {"$ref": "#/$defs/node", "description": "required: the top node"},
    }
    if safety is not None:
        sp = params[safety.name]
        header["safety"] = {
            "type": "object",
            "description": f"parameters of the safety decorator {safety.name} the loader puts "
            "over every file's root",
            "properties": sp.get("properties", {}),
            "additionalProperties": False,
        }
    return {
        "$schema": SCHEMA_DIALECT,
        "$id": TREE_SCHEMA_ID,
        "title": "pico-bt tree file",
        "description": "A behaviour tree for pico-bt (generated by `pico-bt schema trees`).",
        "type": "object",
        "properties": header,
        "required": ["description", "root"],
        "additionalProperties": False,
        "$defs": {"node": node, "include": include, **nodes, **defs},
    }
