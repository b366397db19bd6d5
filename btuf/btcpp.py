"""BehaviorTree.CPP v4 XML, in and out: the one place to import it from.

    xml = to_xml(tree, registry)          # loads in BT.CPP, opens in Groot2
    same = from_xml(xml, registry)        # == tree: ids, roles, mode, next id
    models = models_xml(registry)         # Groot2 models file of every skill

The mapping table is in `btuf.btcpp_names`; writing is `btuf.btcpp_export`,
safe reading `btuf.btcpp_import`.
"""

from __future__ import annotations

from .btcpp_export import models_xml, to_xml
from .btcpp_import import from_xml
from .btcpp_names import MAX_XML_BYTES, MAX_XML_DEPTH, tree_id

__all__ = ["to_xml", "from_xml", "models_xml", "tree_id", "MAX_XML_BYTES", "MAX_XML_DEPTH"]
