"""The reproduction report: every quantitative claim of the paper beside ours (`claims`).

Reads analysis tables and io; may import `cylimpact.analysis`, `cylimpact.io` and
`cylimpact.model`, never figures or cli.
"""
