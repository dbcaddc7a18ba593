#!/usr/bin/python3
"""Schema checks of the OpenAPI document, run by tests/integration/openapi_test.cpp.

    openapi_check.py DIR

DIR holds openapi.json (as the server served it) and answers.json (what the
server answered to one request per documented operation: path template,
method, status, content type, body). Checks, printing one line per problem
and exiting 1 when there is any:
  - every $ref resolves;
  - every example (request bodies, responses, parameters) validates against
    its schema (JSON Schema 2020-12, as OpenAPI 3.1 says);
  - every answer's status is documented for its operation, its media type is
    one the operation lists for that status, and a JSON answer validates
    against that status' schema.
Uses Debian's python3-jsonschema (scripts/install-deps.sh).
"""
import json
import sys

import jsonschema

METHODS = ("get", "put", "post", "delete", "patch")


def pointer(doc, ref):
    if not ref.startswith("#/"):
        raise KeyError(f"only local $refs are used here: {ref}")
    node = doc
    for part in ref[2:].split("/"):
        part = part.replace("~1", "/").replace("~0", "~")
        node = node[part]
    return node


def deref(doc, node):
    while isinstance(node, dict) and "$ref" in node:
        node = pointer(doc, node["$ref"])
    return node


def refs(node, where="#"):
    if isinstance(node, dict):
        for k, v in node.items():
            if k == "$ref" and isinstance(v, str):
                yield where, v
            else:
                yield from refs(v, f"{where}/{k}")
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from refs(v, f"{where}/{i}")


def validator(doc, schema):
    # The schema's "#/components/..." refs resolve against a root that
    # carries the document's components.
    root = {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "components": doc.get("components", {}), "allOf": [schema]}
    return jsonschema.Draft202012Validator(root)


def problems_of(doc, schema, instance):
    return [f"{'/'.join(str(p) for p in e.absolute_path) or '(root)'}: {e.message}"
            for e in validator(doc, schema).iter_errors(instance)]


def main(folder):
    doc = json.load(open(f"{folder}/openapi.json"))
    answers = json.load(open(f"{folder}/answers.json"))
    problems = []
    if doc.get("openapi") != "3.1.0":
        problems.append(f"openapi is {doc.get('openapi')!r}, not 3.1.0")
    for where, ref in refs(doc):
        try:
            pointer(doc, ref)
        except (KeyError, IndexError, TypeError):
            problems.append(f"{where}: $ref {ref} does not resolve")
    if problems:  # the rest needs the refs
        return problems
    examples = 0
    for path, item in doc["paths"].items():
        shared = item.get("parameters", [])
        for method in METHODS:
            op = item.get(method)
            if op is None:
                continue
            name = f"{method.upper()} {path}"
            for param in shared + op.get("parameters", []):
                param = deref(doc, param)
                if "example" in param:
                    examples += 1
                    for p in problems_of(doc, param["schema"], param["example"]):
                        problems.append(f"{name}: parameter {param['name']} example: {p}")
            body = deref(doc, op.get("requestBody", {}))
            for media, content in body.get("content", {}).items():
                if "example" in content:
                    examples += 1
                    for p in problems_of(doc, content["schema"], content["example"]):
                        problems.append(f"{name}: request example: {p}")
            for status, response in op.get("responses", {}).items():
                response = deref(doc, response)
                for media, content in response.get("content", {}).items():
                    if "example" in content:
                        examples += 1
                        for p in problems_of(doc, content.get("schema", {}), content["example"]):
                            problems.append(f"{name}: {status} example: {p}")
    if examples < 20:
        problems.append(f"only {examples} examples were found: the walk is broken")
    checked = 0
    for a in answers:
        name = f"{a['method']} {a['path']}"
        op = doc["paths"].get(a["path"], {}).get(a["method"].lower())
        if op is None:
            problems.append(f"{name}: answered but not documented")
            continue
        response = op.get("responses", {}).get(str(a["status"]))
        if response is None:
            problems.append(f"{name}: status {a['status']} is not documented: {a['body'][:200]}")
            continue
        response = deref(doc, response)
        content = response.get("content", {})
        media = a["content_type"].split(";")[0].strip()
        if not content:
            if a["body"]:
                problems.append(f"{name}: {a['status']} has a body the document does not describe")
            continue
        if media not in content:
            problems.append(f"{name}: {a['status']} is {media}, documented: {sorted(content)}")
            continue
        if media.endswith("json"):
            checked += 1
            for p in problems_of(doc, content[media].get("schema", {}), json.loads(a["body"])):
                problems.append(f"{name}: {a['status']} answer: {p}")
    print(f"openapi_check: {examples} examples, {len(answers)} answers ({checked} JSON bodies "
          f"validated), {len(problems)} problems")
    return problems


if __name__ == "__main__":
    found = main(sys.argv[1])
    for p in found:
        print("  " + p)
    sys.exit(1 if found else 0)
