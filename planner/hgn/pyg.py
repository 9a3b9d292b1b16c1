"""The PyTorch Geometric names STRIPS-HGN uses, imported without PyG 2.8's start-up warning
(its own modules call the deprecated `torch.jit.script` at import, a FutureWarning on stderr)."""
import warnings

with warnings.catch_warnings():
    warnings.filterwarnings("ignore", message=r"`torch.jit.script` is deprecated", category=FutureWarning)
    from torch_geometric.data import Batch, Data
    from torch_geometric.utils import scatter

__all__ = ["Batch", "Data", "scatter"]
