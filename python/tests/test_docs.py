"""Every public class, function, method and property of tvcbf has a docstring."""

import inspect

import tvcbf


def test_everything_public_is_documented():
    missing = []
    assert tvcbf.__doc__ and "compute_scaling" in tvcbf.__doc__
    for name in tvcbf.__all__:
        obj = getattr(tvcbf, name)
        if not (inspect.isclass(obj) or callable(obj)):
            continue
        doc = obj.__doc__ or ""
        # pybind11 puts the signature first; require text beyond it.
        if len(doc.replace(name, "").strip()) < 10:
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for attr, member in vars(obj).items():
                if attr.startswith("_") and attr != "__init__":
                    continue
                text = getattr(member, "__doc__", None) or ""
                if isinstance(member, property):
                    text = member.__doc__ or ""
                if attr == "__init__":
                    text = text.replace("__init__(self: ", "")
                if len(text.strip()) < 3 or text.strip().endswith("-> None") and "\n" not in text.strip():
                    missing.append(f"{name}.{attr}")
    assert not missing, "undocumented: " + ", ".join(missing)


def test_version():
    assert tvcbf.__version__.count(".") == 2
