"""The live page in a real headless Chromium: it follows edits, runs and failures (read from the DOM)."""

from __future__ import annotations

import pytest

from btuf import AddAction, AddCondition, apply_all, new_tree
from view import LiveServer, LiveState

from .browser import chromium



@pytest.fixture(scope="module")
def browser():
    driver = chromium()
    yield driver
    driver.quit()


def wait_for(driver, script: str, timeout: float = 5.0):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout, poll_frequency=0.02).until(lambda d: d.execute_script(script))


ROWS = "return [...document.querySelectorAll('#tree li')].map(li => [li.textContent, li.dataset.status]);"


def test_the_page_follows_an_edit_and_a_run(browser, registry, tmp_path):
    state = LiveState(registry)
    tree = apply_all(new_tree("pick and place"), [AddCondition("ObjectPlacedOnTable"), AddAction("FreeArmFromUnderneathTable"),
                                                  AddAction("ReachObjectWithArm")], registry).tree
    state.show_tree(tree)
    with LiveServer(state) as server:
        browser.get(server.url)
        wait_for(browser, "return document.querySelectorAll('#tree li').length > 0")
        labels = [text for text, _ in browser.execute_script(ROWS)]
        assert "[1. free arm]" in labels and "[2. reach object]" in labels
        # the legend says what the symbols and colours mean
        legend = browser.find_element("id", "legend-panel").text
        assert "?" in legend and "→" in legend and "failed" in legend and "doing it now" in legend
        browser.save_screenshot(str(tmp_path / "before.png"))

        more = apply_all(tree, [AddAction("GraspObjectWithGripper")], registry).tree
        state.show_tree(more)
        wait_for(browser, "return [...document.querySelectorAll('#tree li')].some(li => li.textContent == '[3. grasp object]')")

        reach = next(n for n in more.nodes() if n.skill == "ReachObjectWithArm")
        free = next(n for n in more.nodes() if n.skill == "FreeArmFromUnderneathTable")
        state.show_statuses({free.id: "success", reach.id: "running"})
        wait_for(browser, f"return document.querySelector('#tree li[data-id=\"{reach.id}\"]').dataset.status == 'running'")
        state.show_statuses({free.id: "success", reach.id: "failure", more.root.id: "failure"}, outcome="failure")
        state.show_failure(reach.id, "step 2", "an obstacle is in the way of the object")
        wait_for(browser, "return !document.getElementById('failure').hidden")
        colours = dict(browser.execute_script(
            "return [...document.querySelectorAll('#tree li')].map(li => [li.dataset.id, getComputedStyle(li).backgroundColor]);"))
        assert colours[reach.id] == "rgb(244, 163, 163)" and colours[free.id] == "rgb(183, 228, 199)"
        assert colours[more.root.id] == "rgb(244, 163, 163)"  # a failed run never looks green at the top
        assert "an obstacle is in the way" in browser.find_element("id", "tree").text
        state.say("robot", "I could not reach the object. How should I handle this?")
        wait_for(browser, "return document.getElementById('dialogue').textContent.includes('How should I handle this?')")
        browser.save_screenshot(str(tmp_path / "after.png"))


def test_a_second_tab_and_a_reconnect_see_the_live_state(browser, registry):
    state = LiveState(registry)
    state.show_tree(new_tree("first"))
    with LiveServer(state) as server:
        browser.get(server.url)
        wait_for(browser, "return document.getElementById('title').textContent.includes('first')")
        browser.switch_to.new_window("tab")
        browser.get(server.url)
        state.show_tree(new_tree("second"))
        wait_for(browser, "return document.getElementById('title').textContent.includes('second')")
        browser.switch_to.window(browser.window_handles[0])
        wait_for(browser, "return document.getElementById('title').textContent.includes('second')")
        browser.switch_to.window(browser.window_handles[1])
        browser.close()
        browser.switch_to.window(browser.window_handles[0])
