"""Every model file safehands ships parses in a namespace-aware XML parser (Python's
xml.etree, as ROS's urdf_parser_py and lxml use): the safehands: prefix is declared.
   namespace_test.py DIR [DIR ...]"""
import pathlib
import sys
import xml.etree.ElementTree as ET

NS = "https://safehands.dev/urdf"
count = 0
for root in sys.argv[1:]:
    for path in sorted(pathlib.Path(root).rglob("*.urdf")):
        tree = ET.parse(path)  # raises on an undeclared prefix ("unbound prefix")
        extensions = [e for e in tree.iter() if e.tag.startswith("{" + NS + "}")]
        if tree.getroot().tag != "robot":
            sys.exit(f"{path}: root element {tree.getroot().tag}, not robot")
        print(f"{path}: {len(extensions)} safehands elements")
        count += 1
if count == 0:
    sys.exit("no URDF files found")
print(f"{count} model files parse with their namespace declared")
