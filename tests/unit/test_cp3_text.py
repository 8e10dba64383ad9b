"""The CP3 instruction-graph text: every form of its grammar reads, and every error says where."""

from __future__ import annotations

import pytest

from adaptation_manager.execution.cp3_text import Do, End, Goto, IfElse, parse_cp3_text, tokenize
from adaptation_manager.execution.graph_errors import InstructionGraphError


def test_every_content_form_of_the_grammar_reads() -> None:
    graph = parse_cp3_text(
        'P(V(1, do Move(5, 0, 0.2, 0, 0) until Stop(0.1, "landmark[1]") then 5),\n'
        "V(5, if Visible(%landmark[3]%) then 6 else 7)::\n"
        "V(6, do Say(%Can I get a coffee please?%) then 8)::\n"
        "V(7, goto 8)::\n"
        "V(8, end)::\n"
        "nil)")
    first, branch, say, jump, end = graph.vertices
    assert isinstance(first.content, Do) and first.content.until is not None
    assert first.content.action.args == (5.0, 0.0, 0.2, 0.0, 0.0)
    assert first.content.until.args == (0.1, "landmark[1]") and first.content.next == 5
    assert isinstance(branch.content, IfElse)
    assert (branch.content.condition.args, branch.content.then, branch.content.otherwise) == (("landmark[3]",), 6, 7)
    assert isinstance(say.content, Do) and say.content.action.args == ("Can I get a coffee please?",)
    assert isinstance(jump.content, Goto) and jump.content.next == 8
    assert isinstance(end.content, End)
    assert [v.id for v in graph.vertices] == [1, 5, 6, 7, 8]  # as listed: ids need not be in order


def test_numbers_strings_and_whitespace_as_the_original_lexer_reads_them() -> None:
    graph = parse_cp3_text("P  (\tV(1,do MoveAbsH(-6.22,\n  0, 0.68 ,-3.1416)then 2.0) ,V(2 , end)::nil  )\n")
    do = graph.vertices[0].content
    assert isinstance(do, Do) and do.action.args == (-6.22, 0.0, 0.68, -3.1416) and do.next == 2
    assert do.action.text == "MoveAbsH(-6.22, 0, 0.68, -3.1416)"
    assert (graph.vertices[1].line, graph.vertices[1].column) == (2, 31)
    spaced = parse_cp3_text("P(V(1, do SetSensor (%KINECT%, %off%) then 2), V(2, end):: nil)")
    assert isinstance(spaced.vertices[0].content, Do)
    assert spaced.vertices[0].content.action.args == ("KINECT", "off")


def test_tokens_carry_line_and_column() -> None:
    tokens = list(tokenize("P(\n  V(12"))
    assert [(t.kind, t.line, t.column) for t in tokens] == [
        ("NAME", 1, 1), ("(", 1, 2), ("NAME", 2, 3), ("(", 2, 4), ("NUM", 2, 5), ("EOF", 2, 7)]


@pytest.mark.parametrize(("text", "message"), [
    ("", r"^line 1, column 1: a program starts with 'P\(', found the end of the text$"),
    ("Q(V(1, end), nil)", r"^line 1, column 1: a program starts with 'P\(', found 'Q'$"),
    ("P(V(1, end):: nil)",
     r"^line 1, column 12: expected ',' after the first vertex \(the grammar is P\(vertex, vertex:: ... ::nil\)\), "
     r"found '::'$"),
    ("P(V(1, end), V(2, end))", r"^line 1, column 23: expected '::' after a vertex, found '\)'$"),
    ("P(V(1, end), V(2, end)::", r"^line 1, column 25: the list of vertices must end with 'nil'$"),
    ("P(V(1, end), nil) x", r"^line 1, column 19: expected nothing after the program's closing '\)', found 'x'$"),
    ("P(V(1.5, end), nil)", r"^line 1, column 5: the vertex id must be an integer, got 1.5$"),
    ("P(V(0, end), nil)", r"^line 1, column 5: the vertex id must be between 1 and 4294967295, got 0$"),
    ("P(V(1, do MoveAbsH(1, 2, 0.3, 0) then 2.5), V(2, end)::nil)",
     r"^line 1, column 39: vertex 1: MoveAbsH\(1, 2, 0.3, 0\): the vertex after 'then' must be an integer, got 2.5$"),
    ("P(V(1, do MoveAbsH(1, 2, 0.3) then 2), V(2, end)::nil)",
     r"^line 1, column 11: vertex 1: MoveAbsH\(1, 2, 0.3\): MoveAbsH takes 4 arguments, got 3$"),
    ("P(V(1, do SetSensor(%KINECT%, 1) then 2), V(2, end)::nil)",
     r"^line 1, column 31: vertex 1: SetSensor\(%KINECT%, 1\): argument 2 of SetSensor must be a string"),
    ("P(V(1, do Fly(1) then 2), V(2, end)::nil)",
     r"^line 1, column 11: vertex 1: 'Fly' is not a CP3 instruction-graph action \(known: Move, Say,"),
    ("P(V(1, do MoveAbsH(1, 2, 0.3, 0) thn 2), V(2, end)::nil)",
     r"^line 1, column 34: vertex 1: MoveAbsH\(1, 2, 0.3, 0\): expected 'then', found 'thn'$"),
    ("P(V(1, make), nil)", r"^line 1, column 8: vertex 1: expected 'do', 'if', 'goto' or 'end', found 'make'$"),
    ("P(V(1, if Near(%x%) then 2 else 3), nil)",
     r"^line 1, column 11: vertex 1: 'Near' is not a CP3 instruction-graph condition \(known: Visible, Stop\)$"),
    ("P(V(1, do Say(%unclosed) then 2), nil)", r"^line 1, column 15: vertex 1: string opened with % is never closed$"),
    ("P(V(1, end),\nV(2, ...)::nil)", r"^line 2, column 6: vertex 2: unexpected character '\.'$"),
    ("P(V(1, do Charge(-) then 2), nil)", r"^line 1, column 18: vertex 1: '-' must be followed by digits$"),
    ("P(V(1, do Charge(1.) then 2), nil)", r"^line 1, column 18: vertex 1: number '1.' needs digits after the point$"),
    ("P(V(1, do Charge(1e3) then 2), nil)",
     r"^line 1, column 19: vertex 1: Charge: expected ',' or '\)' in the arguments of Charge, found 'e3'$"),
    ("P(V(1, do Say(x) then 2), nil)",
     r"^line 1, column 15: vertex 1: Say: an argument of Say must be a number or a %string%, found 'x'$"),
])
def test_malformed_text_is_refused_naming_line_column_and_vertex(text: str, message: str) -> None:
    with pytest.raises(InstructionGraphError, match=message):
        parse_cp3_text(text)


def test_an_error_carries_the_vertex_and_the_action_for_the_result_fields() -> None:
    with pytest.raises(InstructionGraphError) as caught:
        parse_cp3_text("P(V(1, end),\nV(7, do MoveAbsH(1, 2) then 1)::nil)")
    assert (caught.value.vertex, caught.value.failed_action, caught.value.line) == (7, "MoveAbsH", 2)
