"""nbval collects every notebook here but the drafts listed below (none at present): a draft
is a notebook whose solve does not converge reliably yet, which would make ``./run test`` fail
or run for many minutes. Open a draft in Jupyter to run it."""

collect_ignore: list[str] = []
